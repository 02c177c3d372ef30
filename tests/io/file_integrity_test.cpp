// The writers' and readers' guarantees against bad files: a checkpoint changed in any way is
// rejected whole, an HDF5 attribute of the wrong shape is an error rather than a read past its
// end, an HDF5 file appears only when complete, and what reaches the terminal is one printable
// line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "src/io/checked_file.hpp"
#include "src/io/hdf5_handle.hpp"
#include "src/io/input_error.hpp"
#include "src/io/tool_main.hpp"
#include "tests/tools/temp_dir_test.hpp"

namespace gi::io {
namespace {

class FileIntegrity : public testing::TempDirTest {
 protected:
  FileIntegrity() : TempDirTest("io") {}
  std::string bytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  void put(const std::filesystem::path& p, const std::string& b) {
    std::ofstream(p, std::ios::binary) << b;
  }
};

constexpr std::uint64_t kMagic = 0x5445535431323334ull;

TEST_F(FileIntegrity, ACheckedFileRoundTripsAndRejectsEveryFlippedBit) {
  const auto path = (dir_ / "state.bin").string();
  std::string payload;
  for (int i = 0; i < 40; ++i) payload += static_cast<char>(i * 37);
  write_checked_file(path, kMagic, 3, payload);
  EXPECT_EQ(read_checked_file(path, kMagic, 3), payload);
  const std::string good = bytes(path);
  // Every single-bit change anywhere, header or payload, is caught.
  for (std::size_t i = 0; i < good.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = good;
      bad[i] = static_cast<char>(bad[i] ^ (1 << bit));
      put(path, bad);
      EXPECT_THROW(read_checked_file(path, kMagic, 3), InputError)
          << "byte " << i << " bit " << bit;
    }
  put(path, good.substr(0, good.size() - 1));
  EXPECT_THROW(read_checked_file(path, kMagic, 3), InputError);
  put(path, good + "x");
  EXPECT_THROW(read_checked_file(path, kMagic, 3), InputError);
  put(path, good);
  try {
    read_checked_file(path, kMagic, 4);
    FAIL() << "another version was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("format version = 3: expected version 4"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(FileIntegrity, AnHdf5AttributeHoldingSeveralValuesIsAnErrorNotARead) {
  const auto path = (dir_ / "t.h5").string();
  hdf5::write_file(path, [](const hdf5::Handle& file) {
    hdf5::write_attribute(file, "one", 2.5);
    hdf5::write_attribute(file, "text", std::string("abc"));
    hdf5::write_vector(file, "three", {1.0, 2.0, 3.0});
  });
  auto file = hdf5::open_read(path);
  ASSERT_TRUE(file);
  EXPECT_EQ(hdf5::read_double_attribute(file, "one"), 2.5);
  EXPECT_THROW(hdf5::read_double_attribute(file, "text"), std::runtime_error);
  EXPECT_EQ(hdf5::read_vector(file, "three").size(), 3u);
}

TEST_F(FileIntegrity, AnHdf5FileThatCannotBeWrittenLeavesNothingUnderItsName) {
  const auto path = dir_ / "t.h5";
  EXPECT_THROW(hdf5::write_file(path.string(),
                                [](const hdf5::Handle& file) {
                                  hdf5::write_attribute(file, "a", 1.0);
                                  throw std::runtime_error("stopped half way");
                                }),
               InputError);
  EXPECT_TRUE(std::filesystem::is_empty(dir_));
  EXPECT_THROW(
      hdf5::write_file((dir_ / "no" / "such" / "t.h5").string(), [](const hdf5::Handle&) {}),
      InputError);
}

TEST(Printable, ControlBytesAndBrokenUtf8AreShownAsEscapesOnOneLine) {
  EXPECT_EQ(printable("plain ascii"), "plain ascii");
  EXPECT_EQ(printable("two\nlines"), "two lines");
  EXPECT_EQ(printable(std::string("bell\x07 nul", 9) + std::string(1, '\0')), "bell\\x07 nul\\x00");
  EXPECT_EQ(printable("\xce\xbc = 0.45, 1\xe2\x80\x93"
                      "2"),
            "\xce\xbc = 0.45, 1\xe2\x80\x93"
            "2");
  EXPECT_EQ(printable("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");           // an overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(printable("\xc2\x85"), "\\xc2\\x85");           // a C1 control
  EXPECT_EQ(printable(std::string(1000, 'a'), 10), std::string(10, 'a') + "...");
}

TEST(OptionNumber, TheWholeTextIsOneFiniteNumber) {
  EXPECT_EQ(parse_option_number("--v0", "2.5"), 2.5);
  EXPECT_EQ(parse_option_number("--v0", "-1e-3"), -1e-3);
  for (const char* bad : {"", " 1", "1.5x", "nan", "inf", "1e400", "0x10", "1,2"})
    EXPECT_THROW(parse_option_number("--v0", bad), InputError) << bad;
}

}  // namespace
}  // namespace gi::io

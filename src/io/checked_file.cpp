#include "src/io/checked_file.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

#include "src/io/atomic_file.hpp"
#include "src/io/input_error.hpp"

namespace gi::io {

namespace {
struct Header {
  std::uint64_t magic;
  std::uint32_t version, reserved;
  std::uint64_t size, checksum;
};
static_assert(sizeof(Header) == 32);

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}
}  // namespace

void write_checked_file(const std::string& path, std::uint64_t magic, std::uint32_t version,
                        const std::string& payload) {
  const Header header{magic, version, 0, payload.size(), fnv1a64(payload)};
  AtomicFile file(path);
  file.stream().write(reinterpret_cast<const char*>(&header), sizeof header);
  file.stream().write(payload.data(), static_cast<std::streamsize>(payload.size()));
  file.commit();
}

std::string read_checked_file(const std::string& path, std::uint64_t magic, std::uint32_t version) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", "cannot open the file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Header h{};
  if (bytes.size() < sizeof h)
    throw InputError(path, "", "", "not a checkpoint of this tool (too short for its header)");
  std::memcpy(&h, bytes.data(), sizeof h);
  if (h.magic != magic || h.reserved != 0)
    throw InputError(path, "", "", "not a checkpoint of this kind");
  if (h.version != version)
    throw InputError(path, "format version", std::to_string(h.version),
                     "expected version " + std::to_string(version) +
                         " (written by another version of the tool; run it again without "
                         "--resume)");
  if (h.size != bytes.size() - sizeof h)
    throw InputError(path, "", "",
                     "cut short or padded (" + std::to_string(bytes.size() - sizeof h) +
                         " bytes of payload, the header says " + std::to_string(h.size) +
                         "); run again without --resume");
  std::string payload = bytes.substr(sizeof h);
  if (fnv1a64(payload) != h.checksum)
    throw InputError(path, "", "",
                     "checksum mismatch: the file is corrupt; run again without --resume");
  return payload;
}

}  // namespace gi::io

#include "src/io/atomic_file.hpp"

#include <unistd.h>

#include <string>
#include <system_error>

#include "src/io/input_error.hpp"

namespace gi::io {

std::filesystem::path temporary_name_for(const std::filesystem::path& target) {
  std::string name(".");
  name.append(target.filename().string()).append(".partial-").append(std::to_string(::getpid()));
  return target.parent_path() / name;
}

AtomicFile::AtomicFile(std::filesystem::path target)
    : target_(std::move(target)), temporary_(temporary_name_for(target_)) {
  std::error_code ec;
  const auto status = std::filesystem::status(target_, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw InputError(target_.string(), "", "",
                     "exists and is not a regular file (a directory or a device); expected a "
                     "file name to write");
  out_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!out_)
    throw InputError(target_.string(), "", "",
                     "cannot write here (does the directory exist, is it writable?)");
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void AtomicFile::commit() {
  out_.flush();
  out_.close();
  if (!out_) throw InputError(target_.string(), "", "", "writing failed (disk full?)");
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) throw InputError(target_.string(), "", "", "cannot rename into place: " + ec.message());
  committed_ = true;
}

void make_output_directory(const std::filesystem::path& dir, const std::string& option) {
  const std::string where = option.empty() ? dir.string() : option + " " + dir.string();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(where, "", "", "cannot create the output directory: " + ec.message());
  if (!std::filesystem::is_directory(dir))
    throw InputError(where, "", "", "exists and is not a directory");
  // Permission bits do not bind root, and a read-only mount is not in them: try a file.
  const auto probe = temporary_name_for(dir / "write-probe");
  {
    std::ofstream test(probe);
    if (!test) throw InputError(where, "", "", "the output directory is not writable");
  }
  std::filesystem::remove(probe, ec);
}

void check_output_file(const std::filesystem::path& path, const std::string& option) {
  const std::string where = option.empty() ? path.string() : option + " " + path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw InputError(where, "", "", "exists and is not a regular file; expected a file name");
  const auto parent = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  if (!std::filesystem::is_directory(parent, ec))
    throw InputError(where, "", "", "its directory " + parent.string() + " does not exist");
  const auto probe = temporary_name_for(path);
  {
    std::ofstream test(probe);
    if (!test) throw InputError(where, "", "", "its directory is not writable");
  }
  std::filesystem::remove(probe, ec);
}

}  // namespace gi::io

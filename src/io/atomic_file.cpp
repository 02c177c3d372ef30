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

namespace {
// A file may be written under `path`: nothing is there, or a regular file (never a directory or
// a device, which the rename would replace).
void refuse_non_regular(const std::filesystem::path& path, const std::string& where) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw InputError(where, "", "",
                     "exists and is not a regular file (a directory or a device); expected a "
                     "file name to write");
}
// A file can be created beside `target`: permission bits do not bind root, and a read-only
// mount is not in them, so a file is tried.
void probe_writable(const std::filesystem::path& target, const std::string& where,
                    const std::string& what) {
  const auto probe = temporary_name_for(target);
  {
    std::ofstream test(probe);
    if (!test) throw InputError(where, "", "", what);
  }
  std::error_code ignored;
  std::filesystem::remove(probe, ignored);
}
}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target)
    : target_(std::move(target)), temporary_(temporary_name_for(target_)) {
  refuse_non_regular(target_, target_.string());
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
  probe_writable(dir / "write-probe", where, "the output directory is not writable");
}

void check_output_file(const std::filesystem::path& path, const std::string& option) {
  const std::string where = option.empty() ? path.string() : option + " " + path.string();
  refuse_non_regular(path, where);
  std::error_code ec;
  const auto parent = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  if (!std::filesystem::is_directory(parent, ec))
    throw InputError(where, "", "", "its directory " + parent.string() + " does not exist");
  probe_writable(path, where, "its directory is not writable");
}

}  // namespace gi::io

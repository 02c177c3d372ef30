#pragma once
// A file that appears under its final name only when complete: written to a temporary name
// in the same directory and renamed by commit(). Destroyed without commit(), it removes the
// temporary, so an interrupted run never leaves a file that looks finished.

#include <filesystem>
#include <fstream>
#include <string>

namespace gi::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  const std::filesystem::path& temporary_path() const { return temporary_; }
  void commit();  // flush, close, rename; throws InputError naming the file on failure

 private:
  std::filesystem::path target_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

// Creates `dir` (and its parents) when missing and checks that a file can be written in it; an
// InputError naming `option` and the directory otherwise. Called before any work starts.
void make_output_directory(const std::filesystem::path& dir, const std::string& option);

// Checks, before any work starts, that `path` can be written: its directory exists and takes a
// file, and it is not a directory or a device. An InputError naming `option` otherwise.
void check_output_file(const std::filesystem::path& path, const std::string& option);

// The temporary name used for `target` (same directory, hidden, with the process id).
std::filesystem::path temporary_name_for(const std::filesystem::path& target);

}  // namespace gi::io

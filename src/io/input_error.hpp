#pragma once
// Bad input a user can fix: names the source (file or option), the key, the offending value
// and what is expected, in one line. Only a tool's main() catches it, prints it, and exits 2.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace gi::io {

class InputError : public std::runtime_error {
 public:
  // "<source>: <key> = <value>: <expected>", or "<source>: <key>: <expected>" without a value.
  InputError(std::string_view source, std::string_view key, std::string_view value,
             std::string_view expected);
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  // Several violations of one input at once: what() holds them one per line, and a tool prints
  // each line as an error of its own.
  static InputError all(const std::vector<std::string>& lines);
};

// The violations of one input, collected section by section (like Ceres' Options::IsValid): a
// section's first InputError is one line, and throw_if_any() throws them all at once.
class Violations {
 public:
  template <class Read>
  void section(Read&& read) {
    try {
      read();
    } catch (const InputError& e) {
      lines.emplace_back(e.what());
    }
  }
  void throw_if_any() const {
    if (!lines.empty()) throw InputError::all(lines);
  }
  std::vector<std::string> lines;
};

}  // namespace gi::io

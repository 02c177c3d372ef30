#include "src/io/input_error.hpp"

namespace gi::io {

namespace {
std::string compose(std::string_view source, std::string_view key, std::string_view value,
                    std::string_view expected) {
  std::string out(source);
  if (!key.empty()) out.append(": ").append(key);
  if (!value.empty()) out.append(" = ").append(value);
  out.append(": ").append(expected);
  return out;
}
}  // namespace

InputError::InputError(std::string_view source, std::string_view key, std::string_view value,
                       std::string_view expected)
    : std::runtime_error(compose(source, key, value, expected)) {}

InputError InputError::all(const std::vector<std::string>& lines) {
  std::string joined;
  for (const auto& line : lines) joined += (joined.empty() ? "" : "\n") + line;
  return InputError(joined);
}

}  // namespace gi::io

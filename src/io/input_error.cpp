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

}  // namespace gi::io

#pragma once
// One number read from text the strict way: the whole text, and nothing but the number
// ("1.5x", "" and " 1" are not numbers). The trace readers and the tools' options share it.

#include <charconv>
#include <string_view>
#include <system_error>

namespace gi::io {

inline bool parse_number(std::string_view text, double& value) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, value);
  return r.ec == std::errc() && r.ptr == end;
}

}  // namespace gi::io

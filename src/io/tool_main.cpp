#include "src/io/tool_main.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "src/io/input_error.hpp"
#include "src/io/parse_number.hpp"

namespace gi::io {

namespace {
// Length of the valid UTF-8 sequence starting at s[i] (no overlong forms, surrogates or C1
// controls), or 0.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  unsigned char low = 0x80, high = 0xBF;  // the range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
    if (c == 0xC2) low = 0xA0;  // U+0080-U+009F are control characters
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) low = 0xA0;
    if (c == 0xED) high = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) low = 0x90;
    if (c == 0xF4) high = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size() || byte(i + 1) < low || byte(i + 1) > high) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  return n;
}
}  // namespace

std::string printable(std::string_view text, std::size_t limit) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (out.size() >= limit) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n' || c == '\t' || c == '\r') {
      out += ' ';
      ++i;
    } else if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = c >= 0x80 ? utf8_length(text, i) : 0; n > 0) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      out += fmt::format("\\x{:02x}", c);
      ++i;
    }
  }
  return out;
}

void check_names(std::span<const std::string> given, std::span<const std::string_view> known,
                 std::string_view option, std::string_view what) {
  for (const auto& g : given)
    if (std::find(known.begin(), known.end(), g) == known.end())
      throw InputError(
          option, "", g,
          "unknown " + std::string(what) + "; expected one of: " + fmt::format("{}", fmt::join(known, ", ")));
}

double parse_option_number(std::string_view option, std::string_view text) {
  double value = 0.0;
  if (!parse_number(text, value) || !std::isfinite(value))
    throw InputError(option, "", printable(text, 60), "expected a finite number");
  return value;
}

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << fmt::format("{}: error: {} (see {} --help)\n", app.get_name(), printable(e.what()),
                             app.get_name());
    return 2;
  }
  return std::nullopt;
}

// Enough lines to read every violation of a hand-written input; a generated one that breaks
// every row would otherwise flood the terminal.
constexpr std::size_t kMostLines = 50;

int run_tool(std::string_view tool, const std::function<int()>& body) {
  int status = 0;
  try {
    status = body();
  } catch (const InputError& e) {
    // One line per violation (InputError::all), each made printable on its own.
    const std::string_view what = e.what();
    std::size_t lines = 0, start = 0;
    for (; start <= what.size() && lines < kMostLines; ++lines) {
      const std::size_t end = std::min(what.find('\n', start), what.size());
      std::cerr << fmt::format("{}: error: {}\n", tool, printable(what.substr(start, end - start)));
      start = end + 1;
    }
    if (start <= what.size())
      std::cerr << fmt::format("{}: error: ... and {} more\n", tool,
                               1 + std::count(what.begin() + start, what.end(), '\n'));
    status = 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << fmt::format("{}: error: {}\n", tool, printable(e.what()));
    status = 2;
  } catch (const std::exception& e) {
    const std::string what = printable(e.what());
    const bool named = what.rfind("numerical failure", 0) == 0;  // the DEM engine's own words
    std::cerr << fmt::format("{}: {}{}\n", tool, named ? "" : "numerical failure: ", what);
    status = 3;
  }
  std::cout.flush();
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::cerr << fmt::format(
        "{}: error: standard output: writing failed (disk full, or a closed pipe?)\n", tool);
    return status == 0 ? 2 : status;
  }
  return status;
}

}  // namespace gi::io

#pragma once
// What every tool's main() does the same way: one line per error on stderr, never library text
// over several lines or raw bytes from a file; the exit status says which kind (0 ok, 2 bad
// input, 3 numerical failure); and standard output is checked once the tool has written it, so
// that a full disk or a closed pipe is an error, not a silent exit 0.

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace CLI {
class App;
}

namespace gi::io {

// Parses the command line. Returns the exit status when the tool should stop now (0 after
// --help or --version; 2 after a bad option, with the one line "<tool>: error: <what> (see
// <tool> --help)"), nothing when it should go on.
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv);

// Runs the tool's body and maps what it throws to the exit status: io::InputError and
// std::invalid_argument to 2 ("<tool>: error: ..."), anything else to 3 ("<tool>: numerical
// failure: ..."). Then flushes stdout: a failed write is exit 2.
int run_tool(std::string_view tool, const std::function<int()>& body);

// A number given on the command line: the whole text must be one finite number ("" or "1.5x"
// or "nan" is an InputError naming the option).
double parse_option_number(std::string_view option, std::string_view text);

// Names given for an option, each one of `known` (a registry's names): else an InputError naming
// the option, the name and the list ("unknown form; expected one of: ...").
void check_names(std::span<const std::string> given, std::span<const std::string_view> known,
                 std::string_view option, std::string_view what);

// The text made fit for one terminal line: control characters and bytes that are not UTF-8
// shown as \xNN, newlines as spaces, and at most `limit` bytes (an ellipsis marks the cut).
std::string printable(std::string_view text, std::size_t limit = 600);

}  // namespace gi::io

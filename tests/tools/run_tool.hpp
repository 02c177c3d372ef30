#pragma once
// Runs a command-line tool as a user would and captures what it printed and its exit status.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace gi::testing {

struct ToolRun {
  int status = -1;  // exit status
  std::string out, err;
};

inline ToolRun run_tool(const std::string& command) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const auto out_path =
      dir / ("gi_tool_out_" + std::to_string(::getpid()) + "_" + std::to_string(counter));
  const auto err_path =
      dir / ("gi_tool_err_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const std::string full = command + " >" + out_path.string() + " 2>" + err_path.string();
  const int raw = std::system(full.c_str());
  ToolRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return r;
}

inline std::string quoted(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

}  // namespace gi::testing

// Test support: run a command-line tool and capture its exit status, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch.hpp"

namespace bevelsim::test {

struct CliResult {
  int status = -1;  ///< exit status; 128 + signal number when killed by a signal
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `command` (a shell command line) with a time limit, capturing both streams.
inline CliResult run(const std::string& command, int timeout_s = 60) {
  namespace fs = std::filesystem;
  static int counter = 0;
  const fs::path dir = scratch_dir("bevelsim-cli");
  const std::string tag = std::to_string(counter++);
  const fs::path out = dir / ("out" + tag), err = dir / ("err" + tag);
  const std::string cmd = "timeout " + std::to_string(timeout_s) + " " + command + " >" + out.string() + " 2>" +
                          err.string() + " </dev/null";
  const int raw = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

inline std::string quote(const std::string& s) { return "'" + s + "'"; }

}  // namespace bevelsim::test

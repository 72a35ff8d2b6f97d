// A scratch folder per test process, removed when the process ends.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <system_error>

namespace bevelsim::test {

/// The folder `prefix`-PID under the system's temporary directory, created (again) on each call and removed
/// with everything in it when the process ends: ctest runs every test in a process of its own, so nothing a
/// test writes there outlives it (before, each run of the suite left a few dozen folders in /tmp).
inline std::filesystem::path scratch_dir(const std::string& prefix) {
  namespace fs = std::filesystem;
  struct Folders {
    std::map<std::string, fs::path> made;
    ~Folders() {
      for (const auto& entry : made) {
        std::error_code ec;
        fs::remove_all(entry.second, ec);
      }
    }
  };
  static Folders folders;
  const fs::path d = fs::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()));
  fs::create_directories(d);
  folders.made.emplace(prefix, d);
  return d;
}

}  // namespace bevelsim::test

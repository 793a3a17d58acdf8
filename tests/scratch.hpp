// A scratch folder for a test, and what tests read of folders and files in it.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "shell.hpp"

namespace oops_test {

// A folder of its own under the temporary directory, removed afterwards.
struct Scratch {
  explicit Scratch(const std::string& tag)
      : path(std::filesystem::temp_directory_path() /
             ("oops-" + tag + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~Scratch() { std::filesystem::remove_all(path); }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;

  // writes `text` to path/name (its folders made) and returns its path
  std::string file(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = path / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  // the shell command `cmd` run in this folder, its stderr with its stdout
  ShellResult sh(const std::string& cmd) const {
    return run_shell("cd '" + path.string() + "' && { " + cmd + "; } 2>&1");
  }

  std::filesystem::path path;
};

// A file's contents.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Every file and folder under `dir` with its size: what a refused or failed command must not
// change.
inline std::map<std::string, uintmax_t> listing(const std::filesystem::path& dir) {
  std::map<std::string, uintmax_t> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    out[std::filesystem::relative(e.path(), dir).string()] =
        e.is_regular_file() ? e.file_size() : 0;
  return out;
}

}  // namespace oops_test

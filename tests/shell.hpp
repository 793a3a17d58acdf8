// Running a shell command from a test: its exit code and what it wrote to stdout.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace oops_test {

struct ShellResult {
  int code = -1;  // exit code, -1 if it did not exit normally (or could not start)
  std::string out;
};

inline ShellResult run_shell(const std::string& cmd) {
  ShellResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace oops_test

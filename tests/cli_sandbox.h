#pragma once
// Running the rotowarp binary as a user would, in a folder of its own, for the command tests.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <sstream>
#include <string>

#include "temp_dir.h"

namespace rw::test {

namespace fs = std::filesystem;

// The folder commands run in; path() names a file in it.
struct Sandbox {
  TempDir dir;
  std::string path(const std::string& name) const { return dir.file(name); }
  void write(const std::string& name, const std::string& text) const { dir.write(name, text); }
  std::string bytes(const std::string& name) const { return dir.bytes(name); }
};

struct Run {
  int status;
  std::string err;
  std::string out;  // what it printed to stdout
};

// `env`: variables set for this run alone, as the shell takes them ("NAME=value NAME2=value").
inline Run run_rotowarp(const Sandbox& box, const std::string& args, const std::string& env = "") {
  const std::string err = box.path("stderr.txt");
  const std::string cmd = (env.empty() ? "" : "env " + env + " ") + std::string(ROTOWARP_BINARY) + " " + args + " 2> " +
                          err + " > " + box.path("stdout.txt");
  const int raw = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  // Every command a test runs is under the validation layer (ctest sets ROTOWARP_VALIDATION=1,
  // and ROTOWARP_VALIDATION_FEATURES when asked): a message fails the test even when the
  // command itself succeeds.
  const std::string text = ss.str();
  INFO(text);
  CHECK(text.find("vulkan validation") == std::string::npos);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text, box.bytes("stdout.txt")};
}

// One line, naming `file` and saying `what`, exit status 2, and none of `outputs` written.
inline void check_refused(const Sandbox& box, const Run& r, const std::string& file, const std::string& what,
                          std::initializer_list<const char*> outputs) {
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.find(file) != std::string::npos);
  CHECK(r.err.find(what) != std::string::npos);
  for (const char* out : outputs) CHECK_FALSE(fs::exists(box.path(out)));
}

}  // namespace rw::test

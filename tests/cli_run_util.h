// Test helpers of the CLI hardening tests: running chiaro under a time and memory limit
// (a hang or a runaway allocation fails the test instead of the machine), and the checks
// every refused command shares.
#pragma once

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "chiaro/core/image.h"
#include "helpers.h"

namespace chiaro::test {

struct LimitedRun : RunResult {
  bool timed_out = false;
};

/// Runs chiaro with `args`; kills it after `timeout_s` seconds (timed_out, exit code -1).
/// `memory_bytes` > 0 caps its address space, so an attempt to allocate a huge buffer
/// fails at once rather than swapping.
inline LimitedRun run_chiaro_limited(const std::vector<std::string>& args, double timeout_s,
                                     std::size_t memory_bytes = 0) {
  TempDir io;
  const std::string out = io.file("stdout"), err = io.file("stderr");
  const pid_t pid = spawn_chiaro_to(args, out, err, memory_bytes);
  LimitedRun r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.exit_code = r.timed_out ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

/// The refusal contract: exit `code`, and stderr is exactly one "error: ..." line that
/// names every string of `culprits`.
inline void expect_refused(const RunResult& r, int code, const std::vector<std::string>& culprits) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  for (const std::string& c : culprits) EXPECT_NE(r.err.find(c), std::string::npos) << "missing '" << c << "' in: " << r.err;
}

/// Refused with exit 2 (expect_refused) naming every string of `names`, and `output` not written.
inline void expect_refused(const RunResult& r, const std::vector<std::string>& names, const std::string& output) {
  expect_refused(r, 2, names);
  EXPECT_FALSE(std::filesystem::exists(output)) << "written: " << output;
}

/// The bad-input contract of a command: refused with exit 2 (expect_refused) naming `names`,
/// and nothing left in the output folder `out`.
inline void expect_bad_input(const RunResult& r, const std::string& names, const TempDir& out) {
  expect_refused(r, 2, {names});
  EXPECT_TRUE(out.entries().empty()) << "output left behind: " << out.entries().front();
}

/// The scene and painting of the `chiaro shot` and `chiaro pattern --shot` suites, in `dir`:
/// scene.toml (scene_toml with its box and a 32x18 camera image; no [sun] plane_width or
/// centre, so the mask plane is framed on what the camera sees) and paint.png, a 64x36
/// painting of the camera's view, black with its right half white.
class ShotSceneTest : public ::testing::Test {
 protected:
  TempDir dir;
  void SetUp() override {
    write_file(dir.file("scene.toml"), scene_toml("", true, 32, 18));
    Image p(64, 36, 3, 0.0f);
    for (int y = 0; y < 36; ++y) {
      for (int x = 32; x < 64; ++x) p.at(x, y, 0) = p.at(x, y, 1) = p.at(x, y, 2) = 1.0f;
    }
    write_image(dir.file("paint.png"), p);
  }
};

}  // namespace chiaro::test

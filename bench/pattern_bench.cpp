// Timing program for `chiaro pattern` (issue 2): iterations/s, candidate renders/s and z
// against wall time, on the built-in guide and leaf at 512x512 with K = 12, and on real
// guides from ../shared/data when present.
//
//   build/bin/pattern_bench [--long S] [--threads T] [--data DIR] [--config FILE.toml] [--only-builtin]
//
// For each guide it runs the optimiser for --long seconds (default 60) and reports the z
// reached at 0.25, 0.5, 1, 2, 5 s ... and at the end, so "z within 5% of the 60 s z in
// <= 1 s" can be read off directly.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "chiaro/core/config.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/optimizer.h"

using namespace chiaro;

namespace {

PatternParams g_base;

void run(const std::string& name, const Image& guide, double long_s, int threads) {
  PatternParams p = g_base;
  p.width = guide.width;
  p.height = guide.height;
  p.max_iterations = 0;
  p.time_limit = long_s;
  ExecutionContext context(threads);
  PatternOptimizer opt(guide, {builtin_leaf()}, p, context);
  const std::vector<double> marks{0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0, 120.0, 300.0};
  std::size_t next = 0;
  std::vector<std::pair<double, double>> at;  // (time, z)
  int accepted = 0, it_at_1s = 0;
  double z_at_1s = 1.0;
  std::size_t inst_at_1s = 0;
  opt.run([&](const IterationStats& s) {
    accepted += s.accepted;
    if (s.elapsed_s <= 1.0) {
      it_at_1s = s.iteration;
      z_at_1s = s.z_reference;
      inst_at_1s = s.instances;
    }
    while (next < marks.size() && s.elapsed_s >= marks[next]) {
      at.emplace_back(marks[next], s.z_reference);
      ++next;
    }
  });
  const double t = opt.elapsed_s();
  const double ips = opt.iterations() / t;
  std::printf("## %s (%dx%d, K=%d, threads=%d)\n", name.c_str(), guide.width, guide.height, p.candidates, opt.threads());
  std::printf("iterations: %d in %.2f s = %.1f it/s, %.0f candidate renders/s, %.1f%% accepted\n", opt.iterations(), t,
              ips, ips * p.candidates, 100.0 * accepted / std::max(1, opt.iterations()));
  std::printf("first second: %d iterations, z = %.5f, %zu instances\n", it_at_1s, z_at_1s, inst_at_1s);
  std::printf("final: z = %.5f, %zu instances\n", opt.z(), opt.instances().size());
  std::printf("z(1 s) / z(end) = %.3f\n", z_at_1s / opt.z());
  std::printf("| t (s) | z |\n|---|---|\n");
  for (auto [time, z] : at) std::printf("| %.2f | %.5f |\n", time, z);
  std::printf("| %.2f | %.5f |\n\n", t, opt.z());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  double long_s = 60.0;
  int threads = 0;
  std::string data = "../shared/data";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--long") && i + 1 < argc) long_s = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--data") && i + 1 < argc) data = argv[++i];
    else if (!std::strcmp(argv[i], "--config") && i + 1 < argc) {
      const std::string file = argv[++i];
      read_pattern_params(parse_config_file(file), file, g_base);
    } else if (!std::strcmp(argv[i], "--only-builtin")) data = "";
    else {
      std::fprintf(stderr, "usage: pattern_bench [--long S] [--threads T] [--data DIR] [--config FILE.toml] [--only-builtin]\n");
      return 2;
    }
  }
  run("built-in guide, built-in leaf", builtin_guide(512, 512), long_s, threads);
  for (const char* file : {"images/skimage_phantom.png", "images/opencv_pic1.png"}) {
    if (data.empty()) break;
    const auto path = std::filesystem::path(data) / file;
    if (!std::filesystem::exists(path)) {
      std::printf("## %s: skipped (%s not found)\n\n", file, path.c_str());
      continue;
    }
    const Image g = load_guide(path.string(), 512, 512);
    run(file, g, long_s, threads);
  }
  return 0;
}

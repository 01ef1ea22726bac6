// The optimiser's memory estimate (pattern/memory.h) and its refusal, in the library and in
// `chiaro pattern --max-memory`. How close the estimate is to the measured peak is a
// benchmark figure (bench/scale.sh, bench/RESULTS.md), not tested here.
#include <gtest/gtest.h>

#include "chiaro/core/error.h"
#include "chiaro/pattern/memory.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;

namespace {

// `cell` pixels at the tests' 160-px width (cell_size is a fraction of the plane width).
PatternParams sharp(int candidates = 12, int cell = 8) {
  PatternParams p;
  p.candidates = candidates;
  p.cell_size = cell / 160.0;
  return p;
}

std::string refusal(const PatternMemoryEstimate& e, const PatternParams& p, double max_gb, std::uint64_t available,
                    const std::string& flag = "--max-memory GB") {
  try {
    check_pattern_memory(e, 160, 160, p, 1, max_gb, available, flag);
  } catch (const Error& err) {
    EXPECT_EQ(err.kind(), ErrorKind::Input);
    return err.what();
  }
  return {};
}

}  // namespace

TEST(PatternMemory, FrameBuffersAreTheOptimisersPerPixelArrays) {
  // 160x160, one thread, K = 1, 8-px cells: by hand, N = 25600 pixels (the cells' tables
  // of local prefix sums are per pixel), 10 x 10 = 100 tiles of 16 px, 20 x 20 = 400 lattice cells.
  const PatternMemoryEstimate e = estimate_pattern_memory(160, 160, sharp(1), 1);
  const std::uint64_t pixels = 2 * 25600 /* guide */ + 2 * 25600 /* counts */ + 2 * 25600 /* one thread's copy */;
  const std::uint64_t tables = 4 * 25600 /* shadow */ + 2 * 25600 /* coverage */ + 4 * 25600 /* error */;
  const std::uint64_t tiles = 100 * (4 + 5 + 5 + 1 + 4) /* costs, changed and pending sets, taken, pending table */ +
                              100 * (5 + 5 + 4) /* the thread's */ + 2 * 100 * 4 /* part tiles */;
  const std::uint64_t lattice = 400 * (16 + 8);
  EXPECT_EQ(e.frame, pixels + tables + tiles + lattice);
  EXPECT_EQ(e.instance_count, 400u);  // one per lattice cell
  EXPECT_EQ(e.total(), e.frame + e.instances + e.candidates + e.host);
}

TEST(PatternMemory, GrowsWithThreadsCandidatesInstancesAndSize) {
  const PatternMemoryEstimate one = estimate_pattern_memory(160, 160, sharp(1), 1);
  const PatternMemoryEstimate two = estimate_pattern_memory(160, 160, sharp(1), 2);
  // A thread adds a counts copy (2 bytes a pixel) and its tiles' sets (14 bytes a tile).
  EXPECT_EQ(two.frame - one.frame, 2u * 25600 + 14u * 100);
  EXPECT_GT(two.candidates, one.candidates);  // its union-find arrays
  EXPECT_EQ(two.instances, one.instances);
  // K: the candidates grow linearly with K + 1 (the merged one); their part tiles are frame.
  const PatternMemoryEstimate k3 = estimate_pattern_memory(160, 160, sharp(3), 1);
  const PatternMemoryEstimate k7 = estimate_pattern_memory(160, 160, sharp(7), 1);
  EXPECT_EQ(k7.frame - k3.frame, 4u * 100 * 4);
  EXPECT_GT(k7.candidates, k3.candidates * 3 / 2);
  // A continued pattern's instances add to the reference.
  const PatternMemoryEstimate given = estimate_pattern_memory(160, 160, sharp(1), 1, {}, 1000);
  EXPECT_EQ(given.instance_count, one.instance_count + 1000);
  EXPECT_GT(given.instances, one.instances);
  // Coarser cells: fewer lattice cells, fewer instances assumed.
  EXPECT_EQ(estimate_pattern_memory(160, 160, sharp(1, 16), 1).instance_count, 100u);
  // Twice the side: four times the pixels; an instance covers twice the rows (one span per
  // triangle and row), so its spans about double (once its triangles are some rows high).
  const PatternMemoryEstimate big = estimate_pattern_memory(320, 320, sharp(1), 1);
  EXPECT_GT(big.frame, 39 * one.frame / 10);
  EXPECT_LT(big.frame, 41 * one.frame / 10);
  const double spans_1k = estimate_pattern_memory(1024, 1024, sharp(1), 1).spans_per_instance;
  const double spans_2k = estimate_pattern_memory(2048, 2048, sharp(1), 1).spans_per_instance;
  EXPECT_GT(spans_2k, 1.8 * spans_1k);
  EXPECT_LT(spans_2k, 2.3 * spans_1k);
  // The soft objective's layers (counts and blur per thread) outweigh the sharp tables.
  PatternParams soft = sharp(1);
  soft.objective = "soft";
  EXPECT_GT(estimate_pattern_memory(160, 160, soft, 1, {}, 0, false, 2).frame, one.frame);
  EXPECT_THROW(estimate_pattern_memory(0, 10, sharp(), 1), Error);
  EXPECT_THROW(estimate_pattern_memory(10, PatternParams::kMaxSize + 1, sharp(), 1), Error);
}

TEST(PatternMemory, RefusalNamesTheEstimateAndTheBudget) {
  const PatternParams p = sharp(1);
  const PatternMemoryEstimate e = estimate_pattern_memory(160, 160, p, 1);
  const std::string total = std::to_string(e.total()) + " bytes";
  // A budget below the estimate refuses, naming the size, the estimate and the flag.
  const std::string flag = refusal(e, p, 1e-6, 0);
  EXPECT_NE(flag.find("160x160"), std::string::npos) << flag;
  EXPECT_NE(flag.find(total), std::string::npos) << flag;
  EXPECT_NE(flag.find("needs about " + memory_text(double(e.total()))), std::string::npos) << flag;
  EXPECT_NE(flag.find("raise --max-memory GB"), std::string::npos) << flag;
  // The machine's available memory is the budget when none is given.
  const std::string machine = refusal(e, p, 0, e.total() - 1);
  EXPECT_NE(machine.find("available memory"), std::string::npos) << machine;
  EXPECT_NE(machine.find(total), std::string::npos) << machine;
  EXPECT_EQ(refusal(e, p, 0, e.total() - 1, "").find("raise"), std::string::npos);  // no flag to name
  // Within the budget, or nothing known: no refusal.
  EXPECT_EQ(refusal(e, p, 0, e.total()), "");
  EXPECT_EQ(refusal(e, p, 1.0, 0), "");
  EXPECT_EQ(refusal(e, p, 0, 0), "");
  // A given budget wins over the machine's.
  EXPECT_EQ(refusal(e, p, 1.0, 1), "");
  EXPECT_NE(refusal(e, p, 1e-6, ~std::uint64_t(0)), "");
  EXPECT_EQ(memory_text(1.5 * double(1ull << 30)), "1.50 GB");
  EXPECT_EQ(memory_text(3.0 * double(1ull << 20)), "3.0 MB");
}

TEST(CliPatternMemory, ATinyBudgetIsRefusedWithTheEstimateAndNothingWritten) {
  test::TempDir dir;
  const std::string out = dir.file("out");
  std::filesystem::create_directories(out);
  const auto r = test::run_chiaro({"pattern", "--size", "96x96", "--max-memory", "0.0001", "-q", "-o", out + "/p.json",
                                   "--mask", out + "/m.png", "--log", out + "/l.csv", "--snapshots", out + "/snaps"});
  test::expect_refused(r, 2, {"96x96", "needs about", "bytes", "--max-memory"});
  EXPECT_EQ(test::entries_count(out), 0);
  // The flag's own range: above 0, finite.
  test::expect_refused(test::run_chiaro({"pattern", "--max-memory", "0", "-q", "-o", out + "/p.json"}), 2,
                       {"--max-memory"});
  test::expect_refused(test::run_chiaro({"pattern", "--max-memory", "inf", "-q", "-o", out + "/p.json"}), 2,
                       {"--max-memory"});
  EXPECT_EQ(test::entries_count(out), 0);
  // A budget that holds it: the optimisation runs.
  EXPECT_EQ(test::run_chiaro({"pattern", "--size", "96x96", "--max-iterations", "2", "--max-memory", "1", "-q", "-o",
                              out + "/p.json"})
                .exit_code,
            0);
}

TEST(CliPatternMemory, AnAbsurdOptimisationIsRefusedByTheMachinesMemory) {
  // 4096x4096 with K = 1024 on 256 threads: 256 counts copies of 32 MB, 1025 candidates of
  // up to 262144 creations: tens of GB.
  PatternParams p = sharp(1024);
  const PatternMemoryEstimate e = estimate_pattern_memory(4096, 4096, p, 256);
  const std::uint64_t available = available_memory_bytes();
  if (available == 0 || available >= e.total()) GTEST_SKIP() << "this machine has the memory for it";
  test::TempDir dir;
  const std::string out = dir.file("out");
  std::filesystem::create_directories(out);
  // Capped, so that a missing refusal fails at once instead of swapping.
  const auto r = test::run_chiaro_limited({"pattern", "--size", "4096x4096", "--candidates", "1024", "--threads", "256",
                                           "-q", "-o", out + "/p.json", "--mask", out + "/m.png"},
                                          60, std::size_t(4) << 30);
  EXPECT_FALSE(r.timed_out);
  test::expect_refused(r, 2, {"4096x4096", "1024 candidates", "256 threads", "available memory",
                              std::to_string(e.total()) + " bytes"});
  EXPECT_EQ(test::entries_count(out), 0);
}

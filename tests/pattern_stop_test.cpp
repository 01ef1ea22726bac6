// Stopping inside an iteration (time limit, cancellation) and the cells' sums kept by
// compute_cells (docs/algorithms.md §1): an abandoned iteration changes nothing.
#include <gtest/gtest.h>

#include <atomic>

#include "chiaro/core/guide.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/soften.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

/// Requests `token` at the n-th stop poll (counted over all threads).
struct CancelAtPoll {
  CancelToken* token;
  long n;
  std::shared_ptr<std::atomic<long>> polls = std::make_shared<std::atomic<long>>(0);
  void operator()() const {
    if (polls->fetch_add(1) + 1 == n) token->request();
  }
};

Job job_of(const CancelToken& token) {
  Job job;
  job.cancel = &token;
  return job;
}

SoftModel soft_model_for(int w, int h) {
  SoftenParams s;
  s.plane_width = 1.0;
  s.sun_diameter = 5.0;
  s.layers = {SoftenLayer{0.4, 0.5}, SoftenLayer{1.0, 0.5}};
  return soft_model(s, w, h);
}

}  // namespace

TEST(OptimizerStop, CancelInsideTheCreatingIteration) {
  // 1024^2, default parameters: the first iteration creates about 14,000 instances per
  // candidate. A cancel from inside it (the 3rd poll: while the candidates are made) stops
  // run() before the iteration ends, with the reference (empty) kept and valid.
  PatternParams p;
  p.width = p.height = 1024;
  PatternOptimizer opt(builtin_guide(1024, 1024), {builtin_leaf()}, p, test::context(2));
  CancelToken token;
  CancelAtPoll hook{&token, 3};
  opt.set_stop_hook(hook);
  int completed = 0;
  EXPECT_EQ(opt.run([&](const IterationStats&) { ++completed; }, job_of(token)), StopReason::Interrupted);
  EXPECT_GE(hook.polls->load(), 3);
  EXPECT_EQ(completed, 0);
  EXPECT_EQ(opt.iterations(), 0);
  EXPECT_TRUE(opt.instances().empty());
  EXPECT_EQ(opt.z(), opt.z_from_scratch());
  // A valid pattern is written and read back.
  test::TempDir dir;
  Pattern pat;
  pat.shapes = opt.shapes();
  pat.instances = opt.instances();
  pat.params = opt.params();
  pat.z = opt.z();
  pat.iterations = opt.iterations();
  pat.stop_reason = to_string(StopReason::Interrupted);
  save_pattern(dir.file("p.json"), pat);
  EXPECT_EQ(load_pattern(dir.file("p.json")).iterations, 0);
}

TEST(OptimizerStop, TimeLimitInsideTheCreatingIteration) {
  // The hook lets the clock pass the limit inside the first iteration (it waits for it at the
  // first poll): run() ends by the time limit, not after the iteration.
  PatternParams p;
  p.width = p.height = 1024;
  p.time_limit = 0.001;
  PatternOptimizer opt(builtin_guide(1024, 1024), {builtin_leaf()}, p, test::context(2));
  opt.set_stop_hook([&] {
    while (opt.elapsed_s() < 0.001) {
    }
  });
  int completed = 0;
  EXPECT_EQ(opt.run([&](const IterationStats&) { ++completed; }), StopReason::TimeLimit);
  EXPECT_EQ(completed, 0);
  EXPECT_EQ(opt.iterations(), 0);
  EXPECT_TRUE(opt.instances().empty());
  // step(job, deadline) with the deadline passed abandons at once.
  EXPECT_FALSE(opt.step(Job{}, PatternOptimizer::Clock::now()).has_value());
  EXPECT_EQ(opt.iterations(), 0);
}

TEST(OptimizerStop, AbandonedIterationsChangeNoByte) {
  // Iterations cut off at various points (making, rasterizing, scoring, merging) leave the
  // optimiser as it was: going on gives the same bytes as a run that was never stopped, for
  // the sharp objective with and without merging, with a region and with the soft one.
  struct Case {
    const char* name;
    bool merge, region, soft;
  };
  for (const Case& c : {Case{"merge", true, false, false}, Case{"seed rule", false, false, false},
                        Case{"region", true, true, false}, Case{"soft", true, false, true},
                        Case{"soft seed rule", false, false, true}}) {
    SCOPED_TRACE(c.name);
    const int size = c.soft ? 96 : 192;
    PatternParams p;
    p.width = p.height = size;
    p.seed = 5;
    p.merge = c.merge;
    if (c.soft) {
      p.objective = "soft";
      p.shape_size = 0.08;
    }
    auto make = [&](int threads) {
      auto o = std::make_unique<PatternOptimizer>(builtin_guide(size, size), std::vector{builtin_leaf()}, p,
                                                  test::context(threads), c.soft ? soft_model_for(size, size) : SoftModel{});
      if (c.region) o->set_region(size / 4, size / 4, size, size * 3 / 4);
      return o;
    };
    // The uninterrupted run, counting each iteration's polls (a token never requested).
    auto straight = make(1);
    std::vector<long> polls;
    CancelToken never;
    for (int i = 0; i < 8; ++i) {
      CancelAtPoll count{&never, -1};
      straight->set_stop_hook(count, 1);  // a poll at every change and part
      ASSERT_TRUE(straight->step(job_of(never)).has_value());
      polls.push_back(count.polls->load());
    }
    for (int threads : {1, 2}) {
      SCOPED_TRACE(threads);
      auto opt = make(threads);
      int stops = 0;
      for (int i : {0, 1, 4}) {  // the creating iteration, then later ones
        while (opt->iterations() < i) opt->step();
        // Cut off early (the 3rd poll: while the cells are computed, the first time), then at
        // about a third, two thirds and nine tenths of the iteration's polls (a retried
        // iteration polls a little less: its cells are kept from the first try).
        const long n = polls[std::size_t(i)];
        for (long at : {3L, n / 3 + 1, 2 * n / 3, 9 * n / 10}) {
          CancelToken token;
          opt->set_stop_hook(CancelAtPoll{&token, at}, 1);
          EXPECT_FALSE(opt->step(job_of(token)).has_value()) << "iteration " << i << ", poll " << at;
          ++stops;
          opt->set_stop_hook({});
          EXPECT_EQ(opt->iterations(), i);
        }
      }
      EXPECT_EQ(stops, 12);
      for (int i = opt->iterations(); i < 8; ++i) opt->step();
      EXPECT_EQ(opt->iterations(), 8);
      EXPECT_EQ(opt->instances(), straight->instances());
      EXPECT_EQ(opt->z(), straight->z());
      EXPECT_DOUBLE_EQ(opt->z(), opt->z_from_scratch());
    }
  }
}

TEST(OptimizerStop, CellSumsEqualTheFullRecompute) {
  // compute_cells's sums (parallel, any thread count) give exactly the g of sequential
  // full-frame tables, after several accepted iterations, sharp and soft; odd sizes so that
  // the bands and strips end off their grid.
  for (bool soft : {false, true}) {
    for (int threads : {1, 3}) {
      SCOPED_TRACE(testing::Message() << (soft ? "soft" : "sharp") << ", " << threads << " threads");
      const int w = soft ? 97 : 1100, h = soft ? 83 : 70;
      PatternParams p;
      p.width = w;
      p.height = h;
      p.seed = 3;
      if (soft) {
        p.objective = "soft";
        p.shape_size = 0.08;
      }
      const SoftModel model = soft ? soft_model_for(w, h) : SoftModel{};
      PatternOptimizer opt(builtin_guide(w, h), {builtin_leaf()}, p, test::context(threads), model);
      int accepted = 0;
      for (int i = 0; i < 6; ++i) {
        accepted += opt.step().accepted ? 1 : 0;
        const auto [lattice, instance] = opt.cells_from_scratch();
        ASSERT_EQ(opt.lattice_g(), lattice);
        ASSERT_EQ(opt.instance_g(), instance);
      }
      EXPECT_GE(accepted, 3);
      EXPECT_FALSE(opt.instances().empty());
    }
  }
}

TEST(OptimizerStop, IncrementalCellsEqualTheFullRecompute) {
  // After an accept compute_cells updates only the tiles the accept changed and the cells
  // that meet them: after every iteration of a longer run (sharp with and without merging,
  // with a region; cells that are not a multiple of the 16-px tiles; an odd size) its g are
  // exactly those of full-frame tables, also when its update was cut off by a stop and
  // finished by the next iteration.
  struct Case {
    const char* name;
    bool merge, region;
    double cell_size;
  };
  for (const Case& c : {Case{"merge", true, false, 1.0 / 64}, Case{"seed rule", false, false, 1.0 / 25},
                        Case{"region", true, true, 1.0 / 40}}) {
    for (int threads : {1, 2}) {
      SCOPED_TRACE(testing::Message() << c.name << ", " << threads << " threads");
      const int w = 301, h = 157;
      PatternParams p;
      p.width = w;
      p.height = h;
      p.seed = 11;
      p.merge = c.merge;
      p.cell_size = c.cell_size;
      PatternOptimizer opt(builtin_guide(w, h), {builtin_leaf()}, p, test::context(threads));
      if (c.region) opt.set_region(40, 20, 260, 140);
      int accepted = 0;
      for (int i = 0; i < 16; ++i) {
        if (i % 3 == 2) {  // a stop inside the cells' update (its 2nd to 5th poll), finished by the next step
          CancelToken token;
          opt.set_stop_hook(CancelAtPoll{&token, 2 + i % 4}, 1);
          EXPECT_FALSE(opt.step(job_of(token)).has_value());
          opt.set_stop_hook({});
        }
        accepted += opt.step().accepted ? 1 : 0;
        const auto [lattice, instance] = opt.cells_from_scratch();
        ASSERT_EQ(opt.lattice_g(), lattice) << "iteration " << i;
        ASSERT_EQ(opt.instance_g(), instance) << "iteration " << i;
      }
      EXPECT_GE(accepted, 8);
    }
  }
}

TEST(OptimizerStop, AStopWhileTheAcceptRasterisesAbandonsTheIteration) {
  // The accept first rasterises its placements under the stop request: a stop at the last
  // polls of an accepted iteration (those) abandons it, and going on gives the bytes of a run
  // that was never stopped; the creating iteration and a later one, 1 and 2 threads.
  const int size = 160;
  PatternParams p;
  p.width = p.height = size;
  p.seed = 9;
  auto make = [&](int threads) {
    return std::make_unique<PatternOptimizer>(builtin_guide(size, size), std::vector{builtin_leaf()}, p,
                                              test::context(threads));
  };
  auto straight = make(1);
  std::vector<long> polls;
  std::vector<bool> accepted;
  CancelToken never;
  for (int i = 0; i < 6; ++i) {
    CancelAtPoll count{&never, -1};
    straight->set_stop_hook(count, 1);
    const auto stats = straight->step(job_of(never));
    ASSERT_TRUE(stats.has_value());
    polls.push_back(count.polls->load());
    accepted.push_back(stats->accepted);
  }
  ASSERT_TRUE(accepted[0]);
  int later = -1;
  for (int i = 2; i < 6 && later < 0; ++i) later = accepted[std::size_t(i)] ? i : -1;
  ASSERT_GE(later, 0);
  for (int threads : {1, 2}) {
    for (int i : {0, later}) {
      for (long back : {0L, 1L, 2L}) {  // the accept's last polls: its final one, then its chunks'
        SCOPED_TRACE(testing::Message() << threads << " threads, iteration " << i << ", poll n - " << back);
        auto opt = make(threads);
        while (opt->iterations() < i) opt->step();
        CancelToken token;
        opt->set_stop_hook(CancelAtPoll{&token, polls[std::size_t(i)] - back}, 1);
        EXPECT_FALSE(opt->step(job_of(token)).has_value());
        opt->set_stop_hook({});
        EXPECT_EQ(opt->iterations(), i);
        while (opt->iterations() < 6) opt->step();
        EXPECT_EQ(opt->instances(), straight->instances());
        EXPECT_EQ(opt->z(), straight->z());
        EXPECT_DOUBLE_EQ(opt->z(), opt->z_from_scratch());
      }
    }
  }
}

TEST(OptimizerStop, AStopInTheHandOversSetUpOrTheSoftAcceptAbandonsTheIteration) {
  // The full-size tables are made by the first full-size iteration (after the coarse stage's
  // hand-over: its first polls), and the soft objective's accept scatters its blur changes
  // under the stop request (an accepted iteration's last polls). A stop there abandons the
  // iteration, and going on gives the bytes of a run that was never stopped; 1 and 2 threads.
  struct Case {
    const char* name;
    bool soft;
  };
  for (const Case& c : {Case{"hand-over", false}, Case{"soft accept", true}}) {
    SCOPED_TRACE(c.name);
    const int size = c.soft ? 96 : 192;
    PatternParams p;
    p.width = p.height = size;
    p.seed = 3;
    p.candidates = 4;
    if (c.soft) {
      p.objective = "soft";
      p.shape_size = 0.08;
    } else {
      p.working_size = 96;
      p.max_iterations = 5;  // 4 at 96 px, then the full size from iteration 5
    }
    auto make = [&](int threads) {
      return std::make_unique<PatternOptimizer>(builtin_guide(size, size), std::vector{builtin_leaf()}, p,
                                                test::context(threads), c.soft ? soft_model_for(size, size) : SoftModel{});
    };
    const int at = c.soft ? 2 : 4;  // the iteration before the one cut off
    auto straight = make(1);
    long polls = 0;
    CancelToken never;
    for (int i = 0; i < at + 2; ++i) {
      CancelAtPoll count{&never, -1};
      straight->set_stop_hook(count, 1);
      const auto stats = straight->step(job_of(never));
      ASSERT_TRUE(stats.has_value());
      if (i == at) {
        polls = count.polls->load();
        EXPECT_TRUE(stats->accepted);
        EXPECT_FALSE(straight->coarse_stage());
      }
    }
    ASSERT_GT(polls, 6);
    for (int threads : {1, 2}) {
      // The hand-over: its set-up's first polls; the soft accept: the iteration's last ones.
      const std::vector<long> cuts = c.soft ? std::vector<long>{polls, polls - 1, polls - 2} : std::vector<long>{2, 3, 4, 5};
      for (long cut : cuts) {
        SCOPED_TRACE(testing::Message() << threads << " threads, poll " << cut);
        auto opt = make(threads);
        while (opt->iterations() < at) opt->step();  // (no reader: z() would make the tables now)
        CancelToken token;
        opt->set_stop_hook(CancelAtPoll{&token, cut}, 1);
        EXPECT_FALSE(opt->step(job_of(token)).has_value());
        opt->set_stop_hook({});
        EXPECT_EQ(opt->iterations(), at);
        while (opt->iterations() < at + 2) opt->step();
        EXPECT_EQ(opt->instances(), straight->instances());
        EXPECT_EQ(opt->z(), straight->z());
        EXPECT_DOUBLE_EQ(opt->z(), opt->z_from_scratch());
      }
    }
  }
}

TEST(OptimizerStop, RunsTargetZCheckMakesTheHandedOverSumsPolled) {
  // With target_z, run() reads z before every iteration; after the coarse stage's hand-over
  // the full-size sums are made there, under the run's stop request: a cancel from run()'s
  // callback right after the hand-over is seen by that check's first poll (before, no poll
  // ran there: the whole full-size reference was made first). A stop at one of its polls
  // returns with the handed-over pattern kept, and going on gives the bytes of a run that was
  // never stopped; 1 and 2 threads.
  const int size = 192;
  PatternParams p;
  p.width = p.height = size;
  p.seed = 3;
  p.candidates = 4;
  p.working_size = 96;
  p.max_iterations = 5;  // 4 at 96 px, then the full size
  p.target_z = 1e-9;     // never met: checked before every iteration
  auto make = [&](int threads) {
    return std::make_unique<PatternOptimizer>(builtin_guide(size, size), std::vector{builtin_leaf()}, p,
                                              test::context(threads));
  };
  auto straight = make(1);
  std::vector<ShapeInstance> handed;
  EXPECT_EQ(straight->run([&](const IterationStats& s) {
    if (s.iteration == 4) handed = straight->instances();
  }),
            StopReason::MaxIterations);
  ASSERT_FALSE(handed.empty());
  for (int threads : {1, 2}) {
    for (long cut : {1L, 2L, 3L}) {  // the check's polls after the hand-over
      SCOPED_TRACE(testing::Message() << threads << " threads, poll " << cut);
      auto opt = make(threads);
      CancelToken token;
      auto armed = std::make_shared<std::atomic<bool>>(false);
      auto after = std::make_shared<std::atomic<long>>(0);
      opt->set_stop_hook(
          [&token, armed, after, cut] {
            if (armed->load() && after->fetch_add(1) + 1 == cut) token.request();
          },
          1);
      const StopReason r = opt->run(
          [&](const IterationStats& s) {
            if (s.iteration == 4) {
              EXPECT_FALSE(opt->coarse_stage());
              if (cut == 1) token.request();  // the cancel from the callback
              armed->store(true);
            }
          },
          job_of(token));
      EXPECT_EQ(r, StopReason::Interrupted);
      EXPECT_GE(after->load(), cut);  // seen by the check's polls
      EXPECT_EQ(opt->iterations(), 4);
      EXPECT_EQ(opt->instances(), handed);
      opt->set_stop_hook({});
      EXPECT_DOUBLE_EQ(opt->z(), opt->z_from_scratch());
      EXPECT_EQ(opt->run(), StopReason::MaxIterations);
      EXPECT_EQ(opt->iterations(), 5);
      EXPECT_EQ(opt->instances(), straight->instances());
      EXPECT_EQ(opt->z(), straight->z());
    }
  }
}

TEST(OptimizerStop, TheSoftObjectivesSetUpIsPolled) {
  // The soft objective's sums (soft_init: the layers' counts, their blur, the tiles' costs,
  // the workers' copies) are made under the stop request too, row by row: a reference set by
  // set_instances is made by run()'s target_z check (met at once: z < 1), which polls more
  // than once per row of each layer's blur; a stop at any of those polls returns with the
  // reference kept and valid, and its z is the unstopped one; 1 and 2 threads.
  const int size = 96;
  PatternParams p;
  p.width = p.height = size;
  p.seed = 3;
  p.candidates = 4;
  p.objective = "soft";
  p.shape_size = 0.08;
  auto make = [&](int threads) {
    return std::make_unique<PatternOptimizer>(builtin_guide(size, size), std::vector{builtin_leaf()}, p,
                                              test::context(threads), soft_model_for(size, size));
  };
  auto straight = make(1);
  for (int i = 0; i < 2; ++i) straight->step();
  const std::vector<ShapeInstance> pattern = straight->instances();
  ASSERT_FALSE(pattern.empty());
  p.target_z = 1.0;
  for (int threads : {1, 2}) {
    auto counted = make(threads);
    counted->set_instances(pattern);
    CancelToken never;
    CancelAtPoll count{&never, -1};
    counted->set_stop_hook(count, 1);
    EXPECT_EQ(counted->run(nullptr, job_of(never)), StopReason::TargetZ);
    const long polls = count.polls->load();
    EXPECT_GT(polls, 2 * size);  // two layers' blur, a poll per row
    EXPECT_EQ(counted->z(), straight->z());
    for (long cut : {polls / 2, polls - 1, polls}) {  // in the blur, then the workers' copies
      SCOPED_TRACE(testing::Message() << threads << " threads, poll " << cut << " of " << polls);
      auto opt = make(threads);
      opt->set_instances(pattern);
      CancelToken token;
      opt->set_stop_hook(CancelAtPoll{&token, cut}, 1);
      EXPECT_EQ(opt->run(nullptr, job_of(token)), StopReason::Interrupted);
      opt->set_stop_hook({});
      EXPECT_EQ(opt->iterations(), 0);
      EXPECT_EQ(opt->instances(), pattern);
      EXPECT_EQ(opt->z(), straight->z());
      EXPECT_DOUBLE_EQ(opt->z(), opt->z_from_scratch());
    }
  }
}

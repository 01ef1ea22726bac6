#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "progress_log.h"

using chiaro::CancelToken;
using chiaro::ExecutionContext;
using chiaro::Job;

TEST(CancelToken, RequestResetFromAnotherThread) {
  CancelToken t;
  EXPECT_FALSE(t.requested());
  std::thread([&] { t.request(); }).join();
  EXPECT_TRUE(t.requested());
  t.reset();
  EXPECT_FALSE(t.requested());
}

TEST(Job, DefaultIsNotCancellableAndReportIsANoOp) {
  const Job job;
  EXPECT_FALSE(job.cancelled());
  job.report(0.5, "nothing listens");
  EXPECT_NO_THROW(job.throw_if_cancelled("x"));
}

TEST(Job, CancelledFollowsTheToken) {
  CancelToken t;
  Job job;
  job.cancel = &t;
  EXPECT_FALSE(job.cancelled());
  t.request();
  EXPECT_TRUE(job.cancelled());
  try {
    job.throw_if_cancelled("render");
    FAIL() << "no throw";
  } catch (const chiaro::Error& e) {
    EXPECT_EQ(e.kind(), chiaro::ErrorKind::Interrupted);
    EXPECT_EQ(std::string(e.what()), "render: interrupted");
  }
}

TEST(Job, ReportClampsAndPassesTheMessage) {
  chiaro::test::ProgressLog log;
  const Job job = log.job();
  job.report(-0.5, "a");
  job.report(0.25, "b");
  job.report(2.0, "c");
  EXPECT_EQ(log.fractions, (std::vector<double>{0.0, 0.25, 1.0}));
  EXPECT_EQ(log.messages, (std::vector<std::string>{"a", "b", "c"}));
}

TEST(Job, PartMapsProgressOntoARangeAndKeepsTheToken) {
  CancelToken t;
  std::vector<double> f;
  Job job;
  job.cancel = &t;
  job.progress = [&](double x, std::string_view) { f.push_back(x); };
  const Job half = job.part(0.5, 1.0);
  half.report(0.0, "");
  half.report(0.5, "");
  half.report(1.0, "");
  EXPECT_EQ(f, (std::vector<double>{0.5, 0.75, 1.0}));
  t.request();
  EXPECT_TRUE(half.cancelled());
  EXPECT_FALSE(Job{}.part(0, 1).progress);  // no callback in, none out
}

TEST(ExecutionContext, ThreadsAndPool) {
  ExecutionContext one(1);
  EXPECT_EQ(one.threads(), 1);
  EXPECT_EQ(one.pool().size(), 1);
  ExecutionContext three(3);
  EXPECT_EQ(three.threads(), 3);
  EXPECT_EQ(three.process_threads(), chiaro::ProcessThreads::Untouched);
  ExecutionContext all;
  EXPECT_EQ(all.threads(), std::min(chiaro::ThreadPool::hardware_threads(), chiaro::ThreadPool::kMaxThreads));
  EXPECT_THROW(ExecutionContext(-1), chiaro::Error);
  EXPECT_THROW(ExecutionContext(chiaro::ThreadPool::kMaxThreads + 1), chiaro::Error);
  ExecutionContext limit(2, chiaro::ProcessThreads::Limit);
  EXPECT_EQ(limit.process_threads(), chiaro::ProcessThreads::Limit);
}

// Two host threads calling parallel_for on one pool at once: each call runs every item
// exactly once, and no two threads ever run with the same worker index at the same time.
TEST(ThreadPool, ConcurrentCallersAreSerialisedAndCorrect) {
  chiaro::ThreadPool pool(3);
  std::vector<std::atomic<int>> busy(pool.size());
  std::atomic<int> clashes{0};
  std::atomic<int> ready{0};
  auto caller = [&](int seed, std::vector<int>& out) {
    ++ready;
    while (ready.load() < 2) std::this_thread::yield();  // both call at the same time
    for (int round = 0; round < 300; ++round) {
      std::vector<int> slot(257, 0);
      pool.parallel_for(slot.size(), [&](std::size_t i, int w) {
        if (busy[w].fetch_add(1) != 0) ++clashes;
        volatile int spin = 0;  // long enough for the two callers' jobs to overlap
        for (int k = 0; k < 300; ++k) spin = spin + k;
        slot[i] += int(i) * seed + round;
        busy[w].fetch_sub(1);
      });
      for (std::size_t i = 0; i < slot.size(); ++i) {
        if (slot[i] != int(i) * seed + round) out.push_back(int(i));
      }
    }
  };
  std::vector<int> bad_a, bad_b;
  std::thread a([&] { caller(3, bad_a); });
  std::thread b([&] { caller(5, bad_b); });
  a.join();
  b.join();
  EXPECT_TRUE(bad_a.empty());
  EXPECT_TRUE(bad_b.empty());
  EXPECT_EQ(clashes.load(), 0);
}

// A parallel_for from inside an item of the same pool runs inline on that thread with its
// own worker index (it would deadlock if it waited for the busy workers).
TEST(ThreadPool, NestedCallRunsInlineOnTheCallingThread) {
  chiaro::ThreadPool pool(2);
  std::vector<int> inner(64 * 8, -1);
  std::atomic<int> wrong_worker{0};
  EXPECT_EQ(pool.current_worker(), -1);
  pool.parallel_for(8, [&](std::size_t i, int w) {
    if (pool.current_worker() != w) ++wrong_worker;
    const auto self = std::this_thread::get_id();
    pool.parallel_for(64, [&](std::size_t j, int w2) {
      if (w2 != w || std::this_thread::get_id() != self) ++wrong_worker;
      inner[i * 64 + j] = int(i * 64 + j);
    });
  });
  EXPECT_EQ(pool.current_worker(), -1);
  EXPECT_EQ(wrong_worker.load(), 0);
  for (std::size_t k = 0; k < inner.size(); ++k) ASSERT_EQ(inner[k], int(k));
}

TEST(ThreadPool, ExceptionFromAnItemReachesTheCallerAndThePoolStaysUsable) {
  chiaro::ThreadPool pool(2);
  EXPECT_THROW(pool.parallel_for(100, [](std::size_t i, int) { if (i == 37) throw chiaro::Error("item 37"); }),
               chiaro::Error);
  std::atomic<int> n{0};
  pool.parallel_for(100, [&](std::size_t, int) { ++n; });
  EXPECT_EQ(n.load(), 100);
}

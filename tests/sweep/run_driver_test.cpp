// The scheduler's hand-out of threads to runs (threads_per_run, sweep/run_driver.hpp), on a
// synthetic campaign: runs of known work, a pool of T threads, a run progressing at the rate of
// the threads it holds. The rule must keep one run per thread while runs wait (today's scheduler),
// leave no thread idle once none waits, and so finish the campaign's tail sooner.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "sweep/run_driver.hpp"

namespace pipeflow {
namespace {

TEST(ThreadsPerRun, OneEachWhileRunsWaitThenTheSpareThreadsShared) {
  EXPECT_EQ(threads_per_run(8, 8, true), 1);
  EXPECT_EQ(threads_per_run(8, 3, true), 1);  // a run still waits: its thread is coming
  EXPECT_EQ(threads_per_run(8, 8, false), 1);
  EXPECT_EQ(threads_per_run(8, 3, false), 3);  // ceil(8 / 3): no thread idle
  EXPECT_EQ(threads_per_run(8, 1, false), 8);
  EXPECT_EQ(threads_per_run(2, 1, false), 2);
  EXPECT_EQ(threads_per_run(1, 1, false), 1);
  EXPECT_EQ(threads_per_run(4, 0, false), 1);  // nothing running: nothing to share
}

/// Event-stepped campaign: every unit of time each running run does `threads_per_run` units of
/// work (ideal scaling, the rule's own question), at most `threads` runs start, in queue order.
struct Timeline {
  double makespan = 0;
  bool one_each_while_waiting = true;
  bool never_idle = true;  ///< once nothing waits, the shares cover every thread
};
Timeline simulate(std::vector<double> work, int threads, bool share) {
  Timeline t;
  std::size_t next = 0;
  std::vector<double> running;
  const double dt = 0.01;
  while (next < work.size() || !running.empty()) {
    while (next < work.size() && static_cast<int>(running.size()) < threads) running.push_back(work[next++]);
    const bool waiting = next < work.size();
    const long r = static_cast<long>(running.size());
    const int each = share ? threads_per_run(threads, r, waiting) : 1;
    if (waiting && each != 1) t.one_each_while_waiting = false;
    if (share && !waiting && each * r < std::min<long>(threads, r * threads)) t.never_idle = false;
    for (double& w : running) w -= each * dt;
    running.erase(std::remove_if(running.begin(), running.end(), [](double w) { return w <= 1e-12; }), running.end());
    t.makespan += dt;
  }
  return t;
}

TEST(ThreadsPerRun, ASyntheticCampaignsTailFinishesSooner) {
  // 5 runs on 4 threads: the fifth starts when the first ends, then runs alone at the end.
  const std::vector<double> work{4, 4, 4, 4, 4};
  const Timeline serial = simulate(work, 4, false), shared = simulate(work, 4, true);
  EXPECT_TRUE(shared.one_each_while_waiting);
  EXPECT_TRUE(shared.never_idle);
  EXPECT_NEAR(serial.makespan, 8.0, 0.02);  // 4 + 4: the last run alone on one thread
  EXPECT_NEAR(shared.makespan, 5.0, 0.02);  // 4 + 4/4: its tail on all four
  // Three equal runs on 2 threads (the measured case of docs/performance.md): 2 units, not 3...
  EXPECT_NEAR(simulate({1, 1, 1}, 2, false).makespan, 2.0, 0.02);
  EXPECT_NEAR(simulate({1, 1, 1}, 2, true).makespan, 1.5, 0.02);  // ...but 1 + 1/2
  // Unequal runs: never slower than one thread per run, and no idle thread once none waits.
  const std::vector<double> mixed{3, 1, 7, 2, 2, 5, 1, 4};
  for (int threads : {2, 3, 8, 16}) {
    const Timeline a = simulate(mixed, threads, false), b = simulate(mixed, threads, true);
    EXPECT_LE(b.makespan, a.makespan + 1e-9) << threads;
    EXPECT_TRUE(b.one_each_while_waiting) << threads;
    EXPECT_TRUE(b.never_idle) << threads;
  }
}

}  // namespace
}  // namespace pipeflow

// Powell's method on the wrist-like stand-in objective, as the wrist optimisation uses it:
// one solve per frame at 60 fps, each warm-started from the previous frame's solution.
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include "violinhand/powell.hpp"
#include "violinhand/wrist_like_problem.hpp"

namespace violinhand {
namespace {

// Frames in the cycle the benchmark walks through: 10 s of motion at 60 fps, covering the
// targets' whole periods (2 s and 1.5 s).
constexpr int kFramesPerCycle = 600;

// Arg: whether the direction set is kept from frame to frame (warm_start_directions).
void BM_PowellWristFrame(benchmark::State& state) {
  PowellOptions options;
  options.scale = WristLikeProblem::Scale();
  options.warm_start_directions = state.range(0) != 0;
  PowellWorkspace workspace;
  Eigen::VectorXd x = WristLikeProblem::RestState();
  int frame = 0;
  long evaluations = 0;
  for (auto _ : state) {
    if (++frame > kFramesPerCycle) {
      frame = 1;
      x = WristLikeProblem::RestState();
    }
    const WristLikeProblem problem(frame, x);
    const PowellSummary summary = MinimizePowell(problem, x, options, workspace);
    benchmark::DoNotOptimize(x.data());
    evaluations += summary.evaluations;
  }
  state.counters["evaluations"] =
      benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PowellWristFrame)
    ->ArgName("warm_directions")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);

// The objective alone, for the share of a solve spent outside it.
void BM_WristLikeObjective(benchmark::State& state) {
  const WristLikeProblem problem(1, WristLikeProblem::RestState());
  Eigen::VectorXd x = WristLikeProblem::RestState();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(problem(x));
  }
}
BENCHMARK(BM_WristLikeObjective);

}  // namespace
}  // namespace violinhand

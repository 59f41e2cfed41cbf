// The wrist solve of the optimisation mode: G alone, one warm-started Powell wrist solve, and
// one whole frame (wrist, IK, passive fingers) on a typical frame; and the same frame with the
// wrist given, as the NN mode solves it.
#include <benchmark/benchmark.h>

#include "violinhand/motion/wrist.hpp"

namespace violinhand {
namespace {

// A typical frame: first position, the middle finger holding its stop on the A string, the
// others passive; the hand held there for a few frames, as in the middle of a note.
class WristFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State&) override {
    solver_ = std::make_unique<FrameSolver>(HandModel::Adult(), violin_);
    targets_.hand_position_x_m = StopDistance(violin_, 2);
    targets_.state[kMiddle] = FingerState::kSound;
    targets_.pad_constrained[kMiddle] = true;
    targets_.string[kMiddle] = kStringA;
    targets_.target[kMiddle] = StopPointOf(violin_, kStringA, 4).pad_target;
    previous_ = solver_->RestPose(targets_.hand_position_x_m);
    for (int i = 0; i < 5; ++i) previous_ = solver_->Solve(targets_, previous_, kDt).pose;
  }
  void TearDown(const benchmark::State&) override { solver_.reset(); }

 protected:
  static constexpr double kDt = 1.0 / 60.0;
  ViolinModel violin_;
  std::unique_ptr<FrameSolver> solver_;
  FrameTargets targets_;
  HandPose previous_;
};

BENCHMARK_F(WristFixture, WristObjectiveG)(benchmark::State& state) {
  solver_->BeginFrame(targets_, previous_, kDt);
  WristParameters p = ToWristParameters(solver_->options(), previous_.wrist);
  double sign = 1.0;
  for (auto _ : state) {
    // A trial point of a line search: 0.5 mm off the held wrist, IK from the previous angles.
    p[0] += sign * 5e-4;
    sign = -sign;
    benchmark::DoNotOptimize(solver_->EvaluateG(p));
  }
}

BENCHMARK_F(WristFixture, PowellWristSolveWarm)(benchmark::State& state) {
  double evaluations = 0.0, iterations = 0.0;
  for (auto _ : state) {
    solver_->BeginFrame(targets_, previous_, kDt);
    WristParameters p = ToWristParameters(solver_->options(), previous_.wrist);
    const PowellSummary summary = solver_->MinimizeWrist(p);
    evaluations += summary.evaluations;
    iterations += summary.iterations;
    benchmark::DoNotOptimize(p);
  }
  state.counters["evaluations"] =
      benchmark::Counter(evaluations, benchmark::Counter::kAvgIterations);
  state.counters["iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

BENCHMARK_F(WristFixture, FrameSolveWarm)(benchmark::State& state) {
  double evaluations = 0.0;
  for (auto _ : state) {
    const FrameSolution sol = solver_->Solve(targets_, previous_, kDt);
    evaluations += sol.evaluations;
    benchmark::DoNotOptimize(sol.g);
  }
  state.counters["evaluations"] =
      benchmark::Counter(evaluations, benchmark::Counter::kAvgIterations);
}

// The NN mode's frame given its wrist (the networks' inference itself is BM_MlpForward): IK
// of the active fingers, the passive fingers, G's terms and the feasibility check, at the
// held frame's optimised wrist.
BENCHMARK_F(WristFixture, FrameCompleteGivenWrist)(benchmark::State& state) {
  for (auto _ : state) {
    const FrameSolution sol = solver_->SolveWithWrist(targets_, previous_, kDt, previous_.wrist);
    benchmark::DoNotOptimize(sol.g);
  }
}

}  // namespace
}  // namespace violinhand

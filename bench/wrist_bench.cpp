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

// G at trial points of a line search: 0.5 mm either side of the previous frame's wrist, IK
// from the previous angles.
void MeasureG(benchmark::State& state, FrameSolver& solver, const FrameTargets& targets,
              const HandPose& previous, double dt) {
  solver.BeginFrame(targets, previous, dt);
  WristParameters p = ToWristParameters(solver.options(), previous.wrist);
  double sign = 1.0;
  for (auto _ : state) {
    p[0] += sign * 5e-4;
    sign = -sign;
    benchmark::DoNotOptimize(solver.EvaluateG(p));
  }
}

// One Powell wrist solve warm-started from the previous frame's wrist, with its evaluations
// and iterations as counters.
void MeasurePowellSolve(benchmark::State& state, FrameSolver& solver, const FrameTargets& targets,
                        const HandPose& previous, double dt) {
  double evaluations = 0.0, iterations = 0.0;
  for (auto _ : state) {
    solver.BeginFrame(targets, previous, dt);
    WristParameters p = ToWristParameters(solver.options(), previous.wrist);
    const PowellSummary summary = solver.MinimizeWrist(p);
    evaluations += summary.evaluations;
    iterations += summary.iterations;
    benchmark::DoNotOptimize(p);
  }
  state.counters["evaluations"] =
      benchmark::Counter(evaluations, benchmark::Counter::kAvgIterations);
  state.counters["iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

BENCHMARK_F(WristFixture, WristObjectiveG)(benchmark::State& state) {
  MeasureG(state, *solver_, targets_, previous_, kDt);
}

BENCHMARK_F(WristFixture, PowellWristSolveWarm)(benchmark::State& state) {
  MeasurePowellSolve(state, *solver_, targets_, previous_, kDt);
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

// bench/compare.py's frame of G against scipy: the ring finger lands on the A string beside
// the middle finger held there (first position), warm-started from the held frame's wrist,
// with the comparison's tolerances (ftol 1e-8; points and lines to 1e-6).
class LandingFixture : public WristFixture {
 public:
  void SetUp(const benchmark::State& state) override {
    WristFixture::SetUp(state);
    WristOptions options;
    options.powell.ftol = 1e-8;
    options.powell.xtol = 1e-6;
    options.powell.line_tolerance = 1e-6;
    options.powell.max_evaluations = 100000;
    solver_ = std::make_unique<FrameSolver>(HandModel::Adult(), violin_, options);
    previous_ = solver_->RestPose(targets_.hand_position_x_m);
    for (int i = 0; i < 5; ++i) previous_ = solver_->Solve(targets_, previous_, kDt).pose;
    landing_ = targets_;
    landing_.state[kRing] = FingerState::kSound;
    landing_.pad_constrained[kRing] = true;
    landing_.string[kRing] = kStringA;
    landing_.target[kRing] = StopPointOf(violin_, kStringA, 5).pad_target;
  }

 protected:
  FrameTargets landing_;
};

BENCHMARK_F(LandingFixture, WristObjectiveG)(benchmark::State& state) {
  MeasureG(state, *solver_, landing_, previous_, kDt);
}

BENCHMARK_F(LandingFixture, PowellWristSolve)(benchmark::State& state) {
  MeasurePowellSolve(state, *solver_, landing_, previous_, kDt);
}

}  // namespace
}  // namespace violinhand

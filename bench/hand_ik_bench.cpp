// Whole-hand forward kinematics and finger IK. Inputs are drawn once per benchmark and cycled,
// so that a figure is not that of one lucky pose.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "violinhand/hand.hpp"
#include "violinhand/ik.hpp"

namespace violinhand {
namespace {

constexpr int kPoolSize = 4096;

// A wrist over the fingerboard: the hand frame turned so that the fingers point along the
// strings and curl onto them (shared by the benchmarks below).
WristState TypicalWrist() {
  WristState wrist;
  wrist.position = glm::dvec3(0.06, -0.08, 0.03);
  wrist.orientation = glm::angleAxis(1.2, glm::normalize(glm::dvec3(0.3, 0.2, 1.0)));
  return wrist;
}

// Hand poses with every free angle uniform inside its range.
std::vector<HandPose> RandomPoses(const HandModel& hand, int count) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto in = [&](const JointRange& r) { return r.min_rad + unit(rng) * (r.max_rad - r.min_rad); };
  std::vector<HandPose> poses(count);
  for (HandPose& pose : poses) {
    pose.wrist = TypicalWrist();
    for (int d = 0; d < kDigitCount; ++d) {
      const DigitModel& digit = hand.digits[d];
      pose.angles[d] = CoupledAngles(digit, {in(digit.flexion1), in(digit.abduction1), in(digit.flexion2)});
    }
  }
  return poses;
}

// Typical IK problems: a reachable target (the pad of a random pose inside the limits), a
// finger chosen in turn, started cold from the relaxed pose.
std::vector<FingerIkProblem> TypicalProblems(const HandModel& hand, int count) {
  const std::vector<HandPose> poses = RandomPoses(hand, count);
  std::vector<FingerIkProblem> problems(count);
  HandData data;
  for (int i = 0; i < count; ++i) {
    ForwardKinematics(hand, poses[i], data);
    FingerIkProblem& p = problems[i];
    p.wrist = poses[i].wrist;
    p.digit = i % kFingerCount;
    p.target = data.pad_point[p.digit];
    p.start = RelaxedAngles(hand.digits[p.digit]);
  }
  return problems;
}

void BM_HandForwardKinematics(benchmark::State& state) {
  const HandModel hand = HandModel::Adult();
  const std::vector<HandPose> poses = RandomPoses(hand, kPoolSize);
  HandData data;
  size_t i = 0;
  for (auto _ : state) {
    ForwardKinematics(hand, poses[i++ % kPoolSize], data);
    benchmark::DoNotOptimize(data.pad_point);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HandForwardKinematics);

void BM_FingerIkColdStart(benchmark::State& state) {
  const HandModel hand = HandModel::Adult();
  const std::vector<FingerIkProblem> problems = TypicalProblems(hand, kPoolSize);
  const IkOptions options;
  size_t i = 0;
  int unconverged = 0;
  double iterations = 0;
  for (auto _ : state) {
    const FingerIkProblem& p = problems[i++ % kPoolSize];
    std::array<double, 3> q = p.start;
    const IkSummary summary = SolveFingerIk(hand, p.wrist, p.digit, p.target, options, q);
    unconverged += summary.status != IkStatus::kConverged;
    iterations += summary.iterations;
    benchmark::DoNotOptimize(q);
  }
  state.counters["unconverged"] = unconverged;
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FingerIkColdStart);

void BM_FingerIkBatch(benchmark::State& state) {
  const HandModel hand = HandModel::Adult();
  const std::vector<FingerIkProblem> problems = TypicalProblems(hand, static_cast<int>(state.range(0)));
  const IkOptions options;
  std::vector<FingerIkResult> results;
  for (auto _ : state) {
    SolveFingerIkBatch(hand, problems, options, results);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_FingerIkBatch)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace violinhand

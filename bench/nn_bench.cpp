// NN mode against the optimisation mode, side by side in one run: the wrist of a frame from
// the paper's network set, and from Powell's search on G, on the same frames; one NN-mode
// frame whole (networks, IK, passive fingers); and one training epoch of the whole set on
// 50,000 examples.
//
// The networks hold random weights: a forward pass costs the same for any weights, and the
// shipped ones live in a file only the Python package reads.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "violinhand/motion/synthesis.hpp"

namespace violinhand {
namespace {

constexpr double kDt = 1.0 / 60.0;
constexpr int kFrames = 32;

// 32 sampled frames (single fingers and pairs over the strings and positions 1-10), each
// held for a few frames by the optimiser, as in the middle of a note: the warm start the
// optimisation mode has in a typical frame.
class NetworkFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State&) override {
    solver_ = std::make_unique<FrameSolver>(HandModel::Adult(), violin_);
    networks_ = std::make_unique<WristNetworks>(WristNetworks::PaperSet(1));
    workspace_ = networks_->MakeWorkspace();
    const WristExampleOptions options;
    for (int i = 0; targets_.size() < kFrames; ++i) {
      const FrameTargets t = SampleWristConfiguration(violin_, options, i);
      HandPose pose = solver_->RestPose(t.hand_position_x_m);
      FrameSolution solution;
      for (int k = 0; k < 4; ++k) pose = (solution = solver_->Solve(t, pose, kDt)).pose;
      if (!solution.feasible) continue;
      targets_.push_back(t);
      previous_.push_back(pose);
    }
  }
  void TearDown(const benchmark::State&) override {
    solver_.reset();
    networks_.reset();
    targets_.clear();
    previous_.clear();
  }

 protected:
  ViolinModel violin_;
  std::unique_ptr<FrameSolver> solver_;
  std::unique_ptr<WristNetworks> networks_;
  WristNetworkWorkspace workspace_;
  std::vector<FrameTargets> targets_;
  std::vector<HandPose> previous_;
};

BENCHMARK_F(NetworkFixture, NnWristInference)(benchmark::State& state) {
  WristParameters p;
  int n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(networks_->Predict(targets_[n], workspace_, &p));
    benchmark::DoNotOptimize(p);
    n = (n + 1) % kFrames;
  }
}

BENCHMARK_F(NetworkFixture, OptimisedWristSameFrames)(benchmark::State& state) {
  double evaluations = 0.0;
  int n = 0;
  for (auto _ : state) {
    solver_->BeginFrame(targets_[n], previous_[n], kDt);
    WristParameters p = ToWristParameters(solver_->options(), previous_[n].wrist);
    evaluations += solver_->MinimizeWrist(p).evaluations;
    benchmark::DoNotOptimize(p);
    n = (n + 1) % kFrames;
  }
  state.counters["evaluations"] =
      benchmark::Counter(evaluations, benchmark::Counter::kAvgIterations);
}

BENCHMARK_F(NetworkFixture, NnModeFrame)(benchmark::State& state) {
  const SynthesisOptions options;
  int n = 0;
  for (auto _ : state) {
    const FrameSolution solution =
        SolveFrameWithNetworks(*solver_, *networks_, workspace_, options.networks, targets_[n],
                               previous_[n], kDt, options.wrist_top_turn_rate_rad_s);
    benchmark::DoNotOptimize(solution.g);
    n = (n + 1) % kFrames;
  }
}

BENCHMARK_F(NetworkFixture, OptimisationModeFrame)(benchmark::State& state) {
  int n = 0;
  for (auto _ : state) {
    const FrameSolution solution = solver_->Solve(targets_[n], previous_[n], kDt);
    benchmark::DoNotOptimize(solution.g);
    n = (n + 1) % kFrames;
  }
}

// One epoch of the whole set (each of the 20 networks on its share) of 50,000 examples, the
// paper's online backpropagation. The examples' wrists are a smooth function of the lowest
// constrained target (an epoch costs the same for any targets); the configurations are real.
void BM_WristSetEpoch50k(benchmark::State& state) {
  ViolinModel violin;
  const WristExampleOptions sampling;
  std::vector<WristExample> examples(50000);
  for (int i = 0; i < static_cast<int>(examples.size()); ++i) {
    WristExample& e = examples[i];
    e.targets = SampleWristConfiguration(violin, sampling, i);
    const int lowest = WristNetworkFingers(WristNetworkMember(e.targets.pad_constrained))[0];
    const glm::dvec3& t = e.targets.target[lowest];
    e.wrist << t.x, 0.03 + t.y, t.z - 0.1, 10 * t.y, t.x, 0.0;
  }
  WristTrainOptions options;
  options.train.max_epochs = 1;
  options.validation_share = 0.0;
  options.threads = static_cast<int>(state.range(0));
  WristNetworks networks = WristNetworks::PaperSet(1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(TrainWristNetworks(networks, examples, options));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(examples.size()));
}
BENCHMARK(BM_WristSetEpoch50k)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace violinhand

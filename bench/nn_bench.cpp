// NN mode against the optimisation mode, side by side in one run: the wrist of a frame from
// the paper's network set, and from Powell's search on G, on the same frames; an NN-mode
// frame whole (networks, IK, passive fingers, G's terms) when the networks' wrist reaches
// every stop, and when it must be polished; and training the whole set on 50,000 examples.
//
// The networks hold random weights: a forward pass costs the same for any weights, and the
// shipped ones live in a file only the Python package reads (bench/nn_quality.py times NN
// mode with them on whole pieces, and counts the frames it polishes).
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

// A frame whose networks' wrist reaches every stop: the inference, then the rest of the
// frame at that wrist (here the optimiser's, which reaches).
BENCHMARK_F(NetworkFixture, NnModeFrame)(benchmark::State& state) {
  WristParameters p;
  int n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(networks_->Predict(targets_[n], workspace_, &p));
    const FrameSolution solution =
        solver_->SolveWithWrist(targets_[n], previous_[n], kDt, previous_[n].wrist);
    benchmark::DoNotOptimize(solution.g);
    n = (n + 1) % kFrames;
  }
}

// A frame whose networks' wrist leaves a stop out of reach (random weights do, always): the
// polish by Powell from there.
BENCHMARK_F(NetworkFixture, NnModeFramePolished)(benchmark::State& state) {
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

// Training the whole set on 50,000 examples as `violinhand train` does (python/violinhand/
// training.py: the paper's online backpropagation at learning rate 0.04, at most 2000 epochs,
// 10 % of each network's share held out, early stopping after 100 epochs without a better
// validation cost), on Arg threads. The configurations are sampled as for the real examples;
// their wrists are a smooth function of the lowest constrained target, since making 50,000
// examples with the optimiser takes the better part of an hour (an epoch costs the same for
// any targets; how many epochs early stopping lets run is reported as `epochs`).
constexpr int kTrainingExamples = 50000;
constexpr int kRecipeMaxEpochs = 2000;
constexpr int kRecipePatience = 100;

void BM_TrainWristSet50k(benchmark::State& state) {
  ViolinModel violin;
  const WristExampleOptions sampling;
  std::vector<WristExample> examples(kTrainingExamples);
  for (int i = 0; i < kTrainingExamples; ++i) {
    WristExample& e = examples[i];
    e.targets = SampleWristConfiguration(violin, sampling, i);
    const int lowest = WristNetworkFingers(WristNetworkMember(e.targets.pad_constrained))[0];
    const glm::dvec3& t = e.targets.target[lowest];
    e.wrist << t.x, 0.03 + t.y, t.z - 0.1, 10 * t.y, t.x, 0.0;
  }
  WristTrainOptions options;
  options.train.max_epochs = kRecipeMaxEpochs;
  options.train.validation_patience = kRecipePatience;
  options.threads = static_cast<int>(state.range(0));
  double epochs = 0.0;
  for (auto _ : state) {
    WristNetworks networks = WristNetworks::PaperSet(1);
    const WristTrainSummary summary = TrainWristNetworks(networks, examples, options);
    for (const TrainSummary& s : summary.summaries) epochs += s.epochs;
  }
  state.counters["epochs"] =
      benchmark::Counter(epochs / (2 * kWristNetworkMembers), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TrainWristSet50k)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace violinhand

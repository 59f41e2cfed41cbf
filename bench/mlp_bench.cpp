// MLP speed: forward (inference) and one online backprop step for the paper's four
// topologies (section 6.1), one training epoch on 50,000 examples, and one epoch of the whole
// network set. Goals (issue 4): inference <= 1 us per frame; the whole set trained on 50,000
// examples in <= 60 s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "violinhand/mlp.hpp"
#include "violinhand/motion/wrist_networks.hpp"
#include "violinhand/random.hpp"

namespace violinhand {
namespace {

constexpr Activation kSigmoid = Activation::kBinarySigmoid;
constexpr int kTrainingExamples = 50000;  // issue 4's training-set size
constexpr int kBenchInputs = 256;         // distinct inputs cycled through, so nothing is hoisted

std::vector<Activation> Sigmoids(const std::vector<int>& sizes) {
  return std::vector<Activation>(sizes.size() - 1, kSigmoid);
}

// Inputs uniform in [-1, 1], targets a smooth function of them (sines of sums), so that
// training meets the same curvature as on fingertip-to-wrist data.
Examples SmoothExamples(int count, int input_size, int output_size, std::uint64_t seed) {
  DeterministicRandom random(seed);
  Examples examples;
  examples.count = count;
  examples.inputs.resize(static_cast<std::size_t>(count) * input_size);
  examples.targets.resize(static_cast<std::size_t>(count) * output_size);
  for (int n = 0; n < count; ++n) {
    const double* x = &examples.inputs[n * input_size];
    double sum = 0.0;
    for (int i = 0; i < input_size; ++i) {
      examples.inputs[n * input_size + i] = random.Uniform(-1.0, 1.0);
      sum += (i + 1) * x[i];
    }
    for (int k = 0; k < output_size; ++k) {
      examples.targets[n * output_size + k] = std::sin(0.5 * sum + k) + 0.3 * x[k % input_size];
    }
  }
  return examples;
}

Mlp FittedNetwork(const std::vector<int>& sizes, const std::vector<Activation>& activations,
                  const Examples& examples) {
  Mlp net(sizes, activations, 1);
  FitScaling(net, examples);
  return net;
}

void BM_MlpForward(benchmark::State& state, std::vector<int> sizes,
                   std::vector<Activation> activations) {
  const Examples examples = SmoothExamples(kBenchInputs, sizes.front(), sizes.back(), 2);
  const Mlp net = FittedNetwork(sizes, activations, examples);
  MlpWorkspace workspace(net);
  std::vector<double> output(net.output_size());
  int n = 0;
  for (auto _ : state) {
    Forward(net, workspace, &examples.inputs[n * net.input_size()], output.data());
    benchmark::DoNotOptimize(output.data());
    n = (n + 1) % kBenchInputs;
  }
  state.SetItemsProcessed(state.iterations());
}

// What online training does per example: forward, backpropagation, the SGD update.
void BM_MlpBackpropStep(benchmark::State& state, std::vector<int> sizes,
                        std::vector<Activation> activations) {
  const Examples examples = SmoothExamples(kBenchInputs, sizes.front(), sizes.back(), 3);
  Mlp net = FittedNetwork(sizes, activations, examples);
  const Examples scaled = ToNetworkUnits(net, examples);
  MlpWorkspace workspace(net);
  std::vector<double> gradient(net.parameter_count());
  const double rate = TrainOptions().learning_rate;
  int n = 0;
  for (auto _ : state) {
    std::fill(gradient.begin(), gradient.end(), 0.0);
    AccumulateGradient(net, workspace, &scaled.inputs[n * net.input_size()],
                       &scaled.targets[n * net.output_size()], gradient.data());
    double* parameters = net.mutable_parameters();
    for (int k = 0; k < net.parameter_count(); ++k) parameters[k] -= rate * gradient[k];
    benchmark::DoNotOptimize(parameters);
    n = (n + 1) % kBenchInputs;
  }
  state.SetItemsProcessed(state.iterations());
}

// One epoch of Train on 50,000 examples (shuffle, updates, the end-of-epoch cost pass).
void BM_MlpTrainEpoch(benchmark::State& state, std::vector<int> sizes,
                      std::vector<Activation> activations, TrainOptions options) {
  const Examples examples = SmoothExamples(kTrainingExamples, sizes.front(), sizes.back(), 4);
  Mlp net = FittedNetwork(sizes, activations, examples);
  options.max_epochs = 1;
  for (auto _ : state) {
    options.seed += 1;
    benchmark::DoNotOptimize(Train(net, examples, options).final_cost);
  }
  state.SetItemsProcessed(state.iterations() * kTrainingExamples);
}

// The paper's network set (section 6.1): per finger i a 3-3 position and a 3-6-3 orientation
// network, per pair i < j a 6-3 and a 6-6-3; 50,000 examples shared evenly by the ten finger
// sets, each example training its set's position and orientation network for one epoch.
void BM_MlpNetworkSetEpoch(benchmark::State& state) {
  constexpr int kFingerSets = 4 + 6;
  constexpr int kShare = kTrainingExamples / kFingerSets;
  struct Member {
    Examples examples;
    Mlp net;
  };
  std::vector<Member> members;
  for (int set = 0; set < kFingerSets; ++set) {
    const int inputs = set < 4 ? 3 : 6;
    for (const std::vector<int>& sizes :
         {std::vector<int>{inputs, 3}, std::vector<int>{inputs, 6, 3}}) {
      Examples examples = SmoothExamples(kShare, inputs, 3, 10 + set);
      Mlp net = FittedNetwork(sizes, Sigmoids(sizes), examples);
      members.push_back({std::move(examples), std::move(net)});
    }
  }
  TrainOptions options;
  options.max_epochs = 1;
  for (auto _ : state) {
    for (Member& member : members) {
      benchmark::DoNotOptimize(Train(member.net, member.examples, options).final_cost);
    }
  }
  state.SetItemsProcessed(state.iterations() * kTrainingExamples);
  state.counters["networks"] = static_cast<double>(members.size());
  state.counters["epochs_in_60s"] = benchmark::Counter(
      60.0 * state.iterations(), benchmark::Counter::kIsRate);
}

const std::vector<int> k33{3, 3}, k363{3, 6, 3}, k63{6, 3}, k663{6, 6, 3};
// The single network (wrist_networks.hpp, python/violinhand/training.py SINGLE_HIDDEN): four
// fingertips and four active flags in, three hidden layers of 128, the wrist out.
const std::vector<int> kSingle{16, 128, 128, 128, 6};
const std::vector<Activation> kSingleActivations{Activation::kTanh, Activation::kTanh,
                                                 Activation::kTanh, Activation::kLinear};
const std::vector<Activation> kSingleReluActivations{Activation::kRelu, Activation::kRelu,
                                                     Activation::kRelu, Activation::kLinear};

BENCHMARK_CAPTURE(BM_MlpForward, 3-3, k33, Sigmoids(k33));
BENCHMARK_CAPTURE(BM_MlpForward, 3-6-3, k363, Sigmoids(k363));
BENCHMARK_CAPTURE(BM_MlpForward, 6-3, k63, Sigmoids(k63));
BENCHMARK_CAPTURE(BM_MlpForward, 6-6-3, k663, Sigmoids(k663));
BENCHMARK_CAPTURE(BM_MlpForward, 16-128x3-6/tanh, kSingle, kSingleActivations);
BENCHMARK_CAPTURE(BM_MlpForward, 16-128x3-6/relu, kSingle, kSingleReluActivations);

BENCHMARK_CAPTURE(BM_MlpBackpropStep, 3-3, k33, Sigmoids(k33));
BENCHMARK_CAPTURE(BM_MlpBackpropStep, 3-6-3, k363, Sigmoids(k363));
BENCHMARK_CAPTURE(BM_MlpBackpropStep, 6-3, k63, Sigmoids(k63));
BENCHMARK_CAPTURE(BM_MlpBackpropStep, 6-6-3, k663, Sigmoids(k663));
BENCHMARK_CAPTURE(BM_MlpBackpropStep, 16-128x3-6/tanh, kSingle, kSingleActivations);
BENCHMARK_CAPTURE(BM_MlpBackpropStep, 16-128x3-6/relu, kSingle, kSingleReluActivations);

BENCHMARK_CAPTURE(BM_MlpTrainEpoch, 3-6-3/online, k363, Sigmoids(k363), TrainOptions())
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MlpTrainEpoch, 6-6-3/online, k663, Sigmoids(k663), TrainOptions())
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MlpTrainEpoch, 16-128x3-6/tanh/adam128, kSingle, kSingleActivations,
                  WristTrainOptions::SingleNetworkTrainOptions().train)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MlpNetworkSetEpoch)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace violinhand

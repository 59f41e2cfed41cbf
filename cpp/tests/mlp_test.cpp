#include "violinhand/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "violinhand/random.hpp"

namespace violinhand {
namespace {

constexpr Activation kSigmoid = Activation::kBinarySigmoid;

// `count` examples with inputs uniform in [-1, 1] and targets from `function`.
template <typename Function>
Examples MakeExamples(int count, int input_size, int output_size, std::uint64_t seed,
                      Function function) {
  DeterministicRandom random(seed);
  Examples examples;
  examples.count = count;
  examples.inputs.resize(count * input_size);
  examples.targets.resize(count * output_size);
  for (int n = 0; n < count; ++n) {
    double* x = examples.inputs.data() + n * input_size;
    for (int i = 0; i < input_size; ++i) x[i] = random.Uniform(-1.0, 1.0);
    function(x, examples.targets.data() + n * output_size);
  }
  return examples;
}

Examples RandomExamples(int count, int input_size, int output_size, std::uint64_t seed) {
  DeterministicRandom targets(seed + 1000);
  return MakeExamples(count, input_size, output_size, seed, [&](const double*, double* y) {
    for (int k = 0; k < output_size; ++k) y[k] = targets.Uniform(-2.0, 3.0);
  });
}

// Root mean square of (prediction - target) over every output of every example, data units.
double Rmse(const Mlp& net, const Examples& examples) {
  std::vector<double> outputs(examples.targets.size());
  ForwardBatch(net, examples.inputs.data(), examples.count, outputs.data());
  double sum = 0.0;
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    sum += (outputs[k] - examples.targets[k]) * (outputs[k] - examples.targets[k]);
  }
  return std::sqrt(sum / outputs.size());
}

// Central differences of Cost in every parameter against CostGradient, as the largest
// component error relative to the gradient's largest component.
double GradientError(Mlp net, const Examples& examples) {
  std::vector<double> analytic;
  CostGradient(net, examples, &analytic);
  const double step = 1e-5;  // truncation ~ step^2 |E'''| and rounding ~ 1e-16 |E| / step
  double largest = 0.0, error = 0.0;
  for (int k = 0; k < net.parameter_count(); ++k) {
    const double saved = net.parameters()[k];
    net.mutable_parameters()[k] = saved + step;
    const double plus = Cost(net, examples);
    net.mutable_parameters()[k] = saved - step;
    const double minus = Cost(net, examples);
    net.mutable_parameters()[k] = saved;
    const double numeric = (plus - minus) / (2.0 * step);
    largest = std::max(largest, std::abs(numeric));
    error = std::max(error, std::abs(numeric - analytic[k]));
  }
  EXPECT_GT(largest, 1e-3) << "a vanishing gradient would make the comparison empty";
  return error / largest;
}

struct Topology {
  std::vector<int> sizes;
};

// The paper's four networks (section 6.1): position 3-3 and 6-3, orientation 3-6-3, 6-6-3.
const Topology kPaperTopologies[] = {{{3, 3}}, {{3, 6, 3}}, {{6, 3}}, {{6, 6, 3}}};

TEST(Mlp, GradientEqualsCentralDifferencesForEveryActivationAndPaperTopology) {
  for (const Activation activation : {Activation::kBinarySigmoid, Activation::kTanh,
                                      Activation::kRelu, Activation::kLinear}) {
    for (const Topology& topology : kPaperTopologies) {
      const int layers = static_cast<int>(topology.sizes.size()) - 1;
      Mlp net(topology.sizes, std::vector<Activation>(layers, activation), 7);
      const Examples examples =
          RandomExamples(9, topology.sizes.front(), topology.sizes.back(), 3);
      FitScaling(net, examples);
      // Non-zero biases, so that their gradient rows are exercised away from the initial zeros.
      DeterministicRandom random(11);
      for (int l = 0; l < layers; ++l) {
        for (int j = 0; j < topology.sizes[l + 1]; ++j) {
          net.mutable_parameters()[net.biases_offset(l) + j] = random.Uniform(-0.5, 0.5);
        }
      }
      EXPECT_LT(GradientError(net, examples), 1e-6)
          << ActivationName(activation) << " " << net.input_size() << "-" << net.output_size()
          << " with " << layers << " layers";
    }
  }
}

TEST(Mlp, GradientEqualsCentralDifferencesForAMixedDeepNetwork) {
  Mlp net({5, 8, 7, 4}, {Activation::kTanh, Activation::kRelu, Activation::kLinear}, 5);
  const Examples examples = RandomExamples(6, 5, 4, 8);
  FitScaling(net, examples);
  EXPECT_LT(GradientError(net, examples), 1e-6);
}

TEST(Mlp, FitScalingMapsEachFeatureRangeOntoItsInterval) {
  Mlp net({2, 4, 3}, {Activation::kTanh, kSigmoid});
  Examples examples = RandomExamples(50, 2, 3, 4);
  for (int n = 0; n < examples.count; ++n) examples.targets[n * 3 + 2] = 0.25;  // constant
  FitScaling(net, examples, ScalingOptions{{-2.0, 4.0}});
  const auto range = [&](const std::vector<double>& data, int width, int i) {
    double low = data[i], high = data[i];
    for (int n = 0; n < examples.count; ++n) {
      low = std::min(low, data[n * width + i]);
      high = std::max(high, data[n * width + i]);
    }
    return Interval{low, high};
  };
  for (int i = 0; i < 2; ++i) {
    const Interval x = range(examples.inputs, 2, i);
    const AffineMap& map = net.input_map();
    EXPECT_NEAR(map.scale[i] * x.low + map.offset[i], -2.0, 1e-12);
    EXPECT_NEAR(map.scale[i] * x.high + map.offset[i], 4.0, 1e-12);
  }
  const AffineMap& map = net.output_map();
  for (int k = 0; k < 2; ++k) {
    const Interval y = range(examples.targets, 3, k);
    EXPECT_NEAR(map.scale[k] * y.low + map.offset[k], 0.1, 1e-12) << "inside the sigmoid's range";
    EXPECT_NEAR(map.scale[k] * y.high + map.offset[k], 0.9, 1e-12);
  }
  EXPECT_NEAR(map.scale[2] * 0.25 + map.offset[2], 0.5, 1e-12) << "constant: the centre";

  // Forward undoes the output map: with the network's outputs at the interval's centre
  // (zero weights, zero biases into a sigmoid), every output is its range's midpoint.
  std::fill(net.mutable_parameters(), net.mutable_parameters() + net.parameter_count(), 0.0);
  std::vector<double> y(3);
  MlpWorkspace workspace(net);
  Forward(net, workspace, examples.inputs.data(), y.data());
  for (int k = 0; k < 2; ++k) {
    const Interval range_k = range(examples.targets, 3, k);
    EXPECT_NEAR(y[k], 0.5 * (range_k.low + range_k.high), 1e-12);
  }
  EXPECT_NEAR(y[2], 0.25, 1e-12);
}

// XOR with the paper's update rule: a 2-3-1 binary-sigmoid network, online, learning rate
// 0.04 (section 6.2). Targets 0 and 1 sit at 0.1 and 0.9 of the output unit. Seeds 1, 2, 3
// reach MSE 0.01 after 7000, 5000 and 10000 epochs; a 2-2-1 network would do for most seeds
// but sticks in XOR's well-known local minimum for some (7 and 10 of 1..10).
TEST(Mlp, LearnsXorWithThePapersLearningRate) {
  Examples xor_examples;
  xor_examples.count = 4;
  xor_examples.inputs = {0, 0, 0, 1, 1, 0, 1, 1};
  xor_examples.targets = {0, 1, 1, 0};
  constexpr int kEpochs = 12000;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    Mlp net({2, 3, 1}, {kSigmoid, kSigmoid}, seed);
    FitScaling(net, xor_examples);
    TrainOptions options;
    options.max_epochs = kEpochs;
    options.seed = seed;
    const TrainSummary summary = Train(net, xor_examples, options);
    EXPECT_EQ(summary.status, TrainStatus::kHitMaxEpochs);
    EXPECT_EQ(summary.epochs, kEpochs);
    const double rmse = Rmse(net, xor_examples);
    EXPECT_LT(rmse * rmse, 0.01) << "seed " << seed;
    EXPECT_LT(summary.final_cost, summary.initial_cost);
  }
}

// The same problem with mini-batches of all four examples and momentum.
TEST(Mlp, LearnsXorWithMomentumOnFullBatches) {
  Examples xor_examples;
  xor_examples.count = 4;
  xor_examples.inputs = {0, 0, 0, 1, 1, 0, 1, 1};
  xor_examples.targets = {0, 1, 1, 0};
  Mlp net({2, 3, 1}, {kSigmoid, kSigmoid}, 1);
  FitScaling(net, xor_examples);
  TrainOptions options;
  options.batch_size = 4;
  options.learning_rate = 0.5;
  options.momentum = 0.9;
  options.max_epochs = 5000;
  options.cost_tolerance = 1e-4;
  const TrainSummary summary = Train(net, xor_examples, options);
  EXPECT_EQ(summary.status, TrainStatus::kCostTooSmall) << summary.final_cost;
  EXPECT_LT(summary.epochs, options.max_epochs);
  const double rmse = Rmse(net, xor_examples);
  EXPECT_LT(rmse * rmse, 0.01);
}

// A twist of 3-D space: rotation about z by an angle that grows with z, and a sine.
void Twist(const double* x, double* y) {
  const double angle = 0.8 * x[2];
  y[0] = std::cos(angle) * x[0] - std::sin(angle) * x[1];
  y[1] = std::sin(angle) * x[0] + std::cos(angle) * x[1];
  y[2] = std::sin(2.0 * x[2]);
}

// Held-out RMSE of the least-squares affine map y = A x + c fitted to `training` (Eigen's
// QR): what a network without hidden units could at best do.
double AffineFitRmse(const Examples& training, const Examples& held_out) {
  const auto design = [](const Examples& e) {
    Eigen::MatrixXd a(e.count, 4);
    for (int n = 0; n < e.count; ++n) {
      a.row(n) << e.inputs[3 * n], e.inputs[3 * n + 1], e.inputs[3 * n + 2], 1.0;
    }
    return a;
  };
  const auto targets = [](const Examples& e) {
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
        e.targets.data(), e.count, 3);
  };
  const Eigen::MatrixXd coefficients = design(training).colPivHouseholderQr().solve(
      Eigen::MatrixXd(targets(training)));
  const Eigen::MatrixXd residual = design(held_out) * coefficients - targets(held_out);
  return std::sqrt(residual.squaredNorm() / residual.size());
}

TEST(Mlp, OrientationTopologyLearnsASmoothMapToHeldOutPoints) {
  const Examples training = MakeExamples(2000, 3, 3, 21, Twist);
  const Examples held_out = MakeExamples(500, 3, 3, 22, Twist);
  Mlp net({3, 6, 3}, {kSigmoid, kSigmoid}, 4);
  FitScaling(net, training);
  TrainOptions options;
  options.max_epochs = 300;
  const TrainSummary summary = Train(net, training, options, &held_out);
  EXPECT_EQ(summary.epochs, 300);
  ASSERT_EQ(summary.validation_cost_per_epoch.size(), 300u);
  EXPECT_DOUBLE_EQ(summary.final_validation_cost, Cost(net, held_out));
  // Targets span about [-1.4, 1.4]: the six hidden units fit the twist to under 3 % of that
  // (0.065 after 300 epochs, 0.055 after 2000), and far better than the best affine map.
  const double rmse = Rmse(net, held_out);
  EXPECT_LT(rmse, 0.075);
  EXPECT_LT(rmse, AffineFitRmse(training, held_out) / 3.0);
}

TEST(Mlp, SameSeedsGiveBitIdenticalWeights) {
  const Examples training = MakeExamples(300, 3, 3, 5, Twist);
  const auto trained = [&](std::uint64_t init_seed, std::uint64_t shuffle_seed) {
    Mlp net({3, 6, 3}, {kSigmoid, kSigmoid}, init_seed);
    FitScaling(net, training);
    TrainOptions options;
    options.max_epochs = 20;
    options.seed = shuffle_seed;
    Train(net, training, options);
    return net.parameters();
  };
  const std::vector<double> first = trained(1, 2);
  EXPECT_EQ(first, trained(1, 2));  // exact comparison of every double
  EXPECT_NE(first, trained(1, 3)) << "the shuffling seed matters";
  EXPECT_NE(first, trained(4, 2)) << "the initial weights' seed matters";
  EXPECT_NE(Mlp({3, 6, 3}, {kSigmoid, kSigmoid}, 1).parameters(),
            Mlp({3, 6, 3}, {kSigmoid, kSigmoid}, 2).parameters());
}

// The "modern" single network of issue 4: 16 inputs (four fingertips and four flags), two
// hidden tanh layers of 64, a linear output; Adam against plain SGD, same epochs and batches.
TEST(Mlp, AdamBeatsPlainSgdOnTheModernNetworkForTheSameBudget) {
  DeterministicRandom random(9);
  std::vector<double> directions(6 * 16);
  for (double& d : directions) d = random.Uniform(-0.5, 0.5);
  const auto function = [&](const double* x, double* y) {
    for (int k = 0; k < 6; ++k) {
      double s = 0.0;
      for (int i = 0; i < 16; ++i) s += directions[k * 16 + i] * x[i];
      y[k] = std::sin(2.0 * s) + 0.1 * x[k] * x[k + 6];
    }
  };
  const Examples training = MakeExamples(2000, 16, 6, 31, function);
  const Examples validation = MakeExamples(500, 16, 6, 32, function);
  const auto train = [&](Optimizer optimizer, double learning_rate) {
    Mlp net({16, 64, 64, 6}, {Activation::kTanh, Activation::kTanh, Activation::kLinear}, 6);
    FitScaling(net, training);
    TrainOptions options;
    options.optimizer = optimizer;
    options.learning_rate = learning_rate;
    options.batch_size = 32;
    options.max_epochs = 15;
    return Train(net, training, options, &validation);
  };
  const TrainSummary sgd = train(Optimizer::kSgd, 0.04);
  const TrainSummary adam = train(Optimizer::kAdam, 1e-3);
  EXPECT_LT(sgd.final_validation_cost, sgd.initial_validation_cost);
  EXPECT_LT(adam.final_validation_cost, 0.5 * sgd.final_validation_cost)
      << "adam " << adam.final_validation_cost << " sgd " << sgd.final_validation_cost;
}

TEST(Mlp, EarlyStoppingKeepsTheBestValidationEpoch) {
  // Few, noisy examples and a large network: the validation cost turns up while training's falls.
  DeterministicRandom noise(3);
  const auto noisy = [&](const double* x, double* y) {
    Twist(x, y);
    for (int k = 0; k < 3; ++k) y[k] += noise.Uniform(-0.5, 0.5);
  };
  const Examples training = MakeExamples(30, 3, 3, 41, noisy);
  const Examples validation = MakeExamples(200, 3, 3, 42, Twist);
  Mlp net({3, 32, 3}, {Activation::kTanh, Activation::kLinear}, 2);
  FitScaling(net, training);
  TrainOptions options;
  options.optimizer = Optimizer::kAdam;
  options.learning_rate = 0.01;
  options.max_epochs = 3000;
  options.validation_patience = 20;
  const TrainSummary summary = Train(net, training, options, &validation);
  ASSERT_EQ(summary.status, TrainStatus::kValidationStalled);
  ASSERT_LT(summary.epochs, options.max_epochs);
  const auto& curve = summary.validation_cost_per_epoch;
  ASSERT_EQ(static_cast<int>(curve.size()), summary.epochs);
  const auto best = std::min_element(curve.begin(), curve.end());
  EXPECT_EQ(summary.best_epoch, best - curve.begin());
  EXPECT_EQ(summary.epochs - 1 - summary.best_epoch, options.validation_patience);
  EXPECT_EQ(summary.final_validation_cost, *best);
  EXPECT_EQ(Cost(net, validation), *best) << "the best epoch's parameters are restored";
  EXPECT_EQ(Cost(net, training), summary.cost_per_epoch[summary.best_epoch]);
}

TEST(Mlp, DivergenceIsAStatusAndKeepsTheLastFiniteParameters) {
  const Examples training = RandomExamples(100, 1, 1, 2);
  Mlp net({1, 1}, {Activation::kLinear}, 1);
  FitScaling(net, training);
  TrainOptions options;
  options.learning_rate = 10.0;  // the update multiplies the weight error by about 1 - 10 x^2
  options.max_epochs = 1000;
  const TrainSummary summary = Train(net, training, options);
  EXPECT_EQ(summary.status, TrainStatus::kDiverged);
  EXPECT_LT(summary.epochs, options.max_epochs);
  EXPECT_FALSE(std::isfinite(summary.cost_per_epoch.back()));
  EXPECT_EQ(summary.best_epoch, summary.epochs - 2);
  for (double p : net.parameters()) EXPECT_TRUE(std::isfinite(p));
  EXPECT_EQ(Cost(net, training), summary.final_cost);
}

TEST(Mlp, ZeroEpochsOnlyMeasures) {
  const Examples training = RandomExamples(10, 3, 3, 1);
  Mlp net({3, 3}, {kSigmoid}, 1);
  const std::vector<double> before = net.parameters();
  TrainOptions options;
  options.max_epochs = 0;
  const TrainSummary summary = Train(net, training, options);
  EXPECT_EQ(summary.epochs, 0);
  EXPECT_EQ(summary.best_epoch, -1);
  EXPECT_EQ(summary.final_cost, summary.initial_cost);
  EXPECT_EQ(net.parameters(), before);
}

TEST(Mlp, TheStepSizeDecaysByItsFactorEveryEpoch) {
  // One linear unit y = w x + b on one example, online SGD: epoch e steps by
  // rate * decay^e along the gradient (y - t) (x, 1) of E = (y - t)^2 / 2, written out here.
  Examples one;
  one.count = 1;
  one.inputs = {0.5};
  one.targets = {2.0};
  Mlp net({1, 1}, {Activation::kLinear}, 3);
  TrainOptions options;
  options.learning_rate = 0.3;
  options.learning_rate_decay = 0.5;
  options.max_epochs = 4;
  double w = net.parameters()[0], b = net.parameters()[1], rate = options.learning_rate;
  for (int epoch = 0; epoch < options.max_epochs; ++epoch) {
    const double residual = w * 0.5 + b - 2.0;
    w -= rate * residual * 0.5;
    b -= rate * residual;
    rate *= options.learning_rate_decay;
  }
  Train(net, one, options);
  EXPECT_NEAR(net.parameters()[0], w, 1e-15);
  EXPECT_NEAR(net.parameters()[1], b, 1e-15);
  options.learning_rate_decay = 0.0;
  EXPECT_THROW(Train(net, one, options), std::invalid_argument);
  options.learning_rate_decay = 1.5;
  EXPECT_THROW(Train(net, one, options), std::invalid_argument);
}

TEST(Mlp, LayoutOfTheFlatParameters) {
  Mlp net({6, 6, 3}, {kSigmoid, kSigmoid});
  EXPECT_EQ(net.parameter_count(), 6 * 6 + 6 + 6 * 3 + 3);
  EXPECT_EQ(net.weights_offset(0), 0);
  EXPECT_EQ(net.biases_offset(0), 36);
  EXPECT_EQ(net.weights_offset(1), 42);
  EXPECT_EQ(net.biases_offset(1), 60);
  EXPECT_EQ(net.unit_count(), 15);
  EXPECT_THROW(net.weights_offset(2), std::out_of_range);
  // Glorot's bound sqrt(6 / (6 + 6)) holds for the first layer's weights; biases start at 0.
  for (int k = 0; k < 36; ++k) EXPECT_LE(std::abs(net.parameters()[k]), std::sqrt(0.5));
  for (int k = 36; k < 42; ++k) EXPECT_EQ(net.parameters()[k], 0.0);
}

TEST(Mlp, BadArgumentsThrow) {
  EXPECT_THROW(Mlp({3}, {}), std::invalid_argument);
  EXPECT_THROW(Mlp({3, 0, 3}, {kSigmoid, kSigmoid}), std::invalid_argument);
  EXPECT_THROW(Mlp({3, 6, 3}, {kSigmoid}), std::invalid_argument);
  EXPECT_THROW(ActivationFromName("sigmoid"), std::invalid_argument);
  EXPECT_EQ(ActivationFromName("binary_sigmoid"), kSigmoid);
  EXPECT_EQ(OptimizerFromName("adam"), Optimizer::kAdam);

  Mlp net({3, 6, 3}, {kSigmoid, kSigmoid});
  EXPECT_THROW(net.set_parameters(std::vector<double>(5)), std::invalid_argument);
  EXPECT_THROW(net.set_input_map({{1, 0, 1}, {0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(net.set_output_map({{1, 1}, {0, 0}}), std::invalid_argument);
  Mlp other({2, 2}, {kSigmoid});
  MlpWorkspace wrong(other);
  std::vector<double> x(3), y(3);
  EXPECT_THROW(Forward(net, wrong, x.data(), y.data()), std::invalid_argument);

  Examples examples = RandomExamples(5, 3, 3, 1);
  TrainOptions options;
  options.learning_rate = -1.0;
  EXPECT_THROW(Train(net, examples, options), std::invalid_argument);
  options = TrainOptions();
  options.batch_size = 0;
  EXPECT_THROW(Train(net, examples, options), std::invalid_argument);
  examples.targets.pop_back();
  EXPECT_THROW(Train(net, examples), std::invalid_argument);
  EXPECT_THROW(Cost(net, Examples{}), std::invalid_argument);
}

TEST(DeterministicRandom, EngineIsTheStandardsMersenneTwister) {
  // The C++ standard fixes the 10000th output of a default-seeded std::mt19937_64
  // ([rand.predef]); Uniform is its top 53 bits scaled by 2^-53.
  DeterministicRandom random(5489u);
  for (int i = 0; i < 9999; ++i) random.Uniform();
  EXPECT_EQ(random.Uniform(), static_cast<double>(9981545732273789042ull >> 11) * 0x1.0p-53);
}

TEST(DeterministicRandom, IndexCoversItsRangeEvenlyAndShuffleIsAPermutation) {
  DeterministicRandom random(1);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) ++counts[random.Index(7)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);  // 4 standard deviations (sqrt(10000 * 6/7))
  std::vector<int> order(50);
  for (int i = 0; i < 50; ++i) order[i] = i;
  random.Shuffle(order.data(), order.size());
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 50; ++i) EXPECT_EQ(sorted[i], i);
  EXPECT_FALSE(std::is_sorted(order.begin(), order.end()));
}

}  // namespace
}  // namespace violinhand

#include "violinhand/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "violinhand/random.hpp"

namespace violinhand {
namespace {

constexpr Activation kActivations[] = {Activation::kBinarySigmoid, Activation::kTanh,
                                       Activation::kRelu, Activation::kLinear};
constexpr Optimizer kOptimizers[] = {Optimizer::kSgd, Optimizer::kAdam};

// Applies f to pre-activations in place.
void Activate(Activation activation, double* units, int count) {
  switch (activation) {
    case Activation::kBinarySigmoid:
      for (int i = 0; i < count; ++i) units[i] = 1.0 / (1.0 + std::exp(-units[i]));
      break;
    case Activation::kTanh:
      for (int i = 0; i < count; ++i) units[i] = std::tanh(units[i]);
      break;
    case Activation::kRelu:
      for (int i = 0; i < count; ++i) units[i] = units[i] > 0.0 ? units[i] : 0.0;
      break;
    case Activation::kLinear:
      break;
  }
}

// Multiplies `deltas` by f'(s), written through the unit values h = f(s) that the forward
// pass kept, so no pre-activation needs storing.
void MultiplyByDerivative(Activation activation, const double* values, double* deltas, int count) {
  switch (activation) {
    case Activation::kBinarySigmoid:
      for (int i = 0; i < count; ++i) deltas[i] *= values[i] * (1.0 - values[i]);
      break;
    case Activation::kTanh:
      for (int i = 0; i < count; ++i) deltas[i] *= 1.0 - values[i] * values[i];
      break;
    case Activation::kRelu:
      for (int i = 0; i < count; ++i) deltas[i] = values[i] > 0.0 ? deltas[i] : 0.0;
      break;
    case Activation::kLinear:
      break;
  }
}

void RequireMap(const AffineMap& map, int size, const char* name) {
  if (static_cast<int>(map.scale.size()) != size || static_cast<int>(map.offset.size()) != size) {
    throw std::invalid_argument(std::string(name) + " must have " + std::to_string(size) +
                                " scales and offsets, got " + std::to_string(map.scale.size()) +
                                " and " + std::to_string(map.offset.size()));
  }
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(map.scale[i]) || map.scale[i] == 0.0 || !std::isfinite(map.offset[i])) {
      throw std::invalid_argument(std::string(name) + " entry " + std::to_string(i) +
                                  " must have a finite non-zero scale and a finite offset, got " +
                                  std::to_string(map.scale[i]) + " and " +
                                  std::to_string(map.offset[i]));
    }
  }
}

AffineMap IdentityMap(int size) { return AffineMap{std::vector<double>(size, 1.0), std::vector<double>(size, 0.0)}; }

void RequireExamples(const Mlp& net, const Examples& examples, const char* name) {
  const auto count = static_cast<std::size_t>(std::max(examples.count, 0));
  if (examples.count < 1 || examples.inputs.size() != count * net.input_size() ||
      examples.targets.size() != count * net.output_size()) {
    throw std::invalid_argument(
        std::string(name) + " examples must be at least one, with count x " +
        std::to_string(net.input_size()) + " inputs and count x " +
        std::to_string(net.output_size()) + " targets; got count " +
        std::to_string(examples.count) + ", " + std::to_string(examples.inputs.size()) +
        " inputs, " + std::to_string(examples.targets.size()) + " targets");
  }
}

void RequireWorkspace(const Mlp& net, const MlpWorkspace& workspace) {
  if (static_cast<int>(workspace.values.size()) != net.unit_count() ||
      workspace.deltas.size() != workspace.values.size()) {
    throw std::invalid_argument("MlpWorkspace was made for another topology: " +
                                std::to_string(workspace.values.size()) + " units, the network has " +
                                std::to_string(net.unit_count()));
  }
}

// out = W in + b, W (n_out, n_in) row-major. Four units at a time: four independent sums
// hide the adder's latency (twice as fast on 64 x 64), and each sum still adds its terms in
// the order i = 0, 1, ..., so the result is bit for bit that of the one-unit loop.
void AffineLayer(const double* weights, const double* biases, const double* in, int n_in,
                 int n_out, double* out) {
  int j = 0;
  for (; j + 4 <= n_out; j += 4) {
    const double* row0 = weights + j * n_in;
    const double* row1 = row0 + n_in;
    const double* row2 = row1 + n_in;
    const double* row3 = row2 + n_in;
    double sum0 = biases[j], sum1 = biases[j + 1], sum2 = biases[j + 2], sum3 = biases[j + 3];
    for (int i = 0; i < n_in; ++i) {
      sum0 += row0[i] * in[i];
      sum1 += row1[i] * in[i];
      sum2 += row2[i] * in[i];
      sum3 += row3[i] * in[i];
    }
    out[j] = sum0;
    out[j + 1] = sum1;
    out[j + 2] = sum2;
    out[j + 3] = sum3;
  }
  for (; j < n_out; ++j) {
    const double* row = weights + j * n_in;
    double sum = biases[j];
    for (int i = 0; i < n_in; ++i) sum += row[i] * in[i];
    out[j] = sum;
  }
}

// Computes h_1 .. h_L from h_0, which the caller has written to workspace.values.
void Propagate(const Mlp& net, MlpWorkspace& workspace) {
  const std::vector<int>& sizes = net.layer_sizes();
  const double* weights = net.parameters().data();
  double* in = workspace.values.data();
  for (int l = 0; l < net.layer_count(); ++l) {
    const int n_in = sizes[l];
    const int n_out = sizes[l + 1];
    const double* biases = weights + n_in * n_out;
    double* out = in + n_in;
    AffineLayer(weights, biases, in, n_in, n_out, out);
    Activate(net.activations()[l], out, n_out);
    weights = biases + n_out;
    in = out;
  }
}

void ApplyMap(const AffineMap& map, const std::vector<double>& data, std::vector<double>* out) {
  const std::size_t width = map.scale.size();
  out->resize(data.size());
  for (std::size_t k = 0; k < data.size(); ++k) {
    (*out)[k] = map.scale[k % width] * data[k] + map.offset[k % width];
  }
}

double CostInNetworkUnits(const Mlp& net, MlpWorkspace& workspace,
                          const Examples& examples) {
  const int n_in = net.input_size();
  const int n_out = net.output_size();
  const double* outputs = workspace.values.data() + net.unit_offset(net.layer_count());
  double sum = 0.0;
  for (int n = 0; n < examples.count; ++n) {
    ForwardNetworkUnits(net, workspace, examples.inputs.data() + n * n_in);
    const double* target = examples.targets.data() + n * n_out;
    for (int k = 0; k < n_out; ++k) sum += (outputs[k] - target[k]) * (outputs[k] - target[k]);
  }
  return 0.5 * sum / examples.count;
}

// State of the update rule across steps.
class Stepper {
 public:
  Stepper(const TrainOptions& options, int parameter_count)
      : options_(options),
        rate_(options.learning_rate),
        first_moment_(parameter_count, 0.0),
        second_moment_(options.optimizer == Optimizer::kAdam ? parameter_count : 0, 0.0) {}

  // One update of `parameters` with the batch's summed gradient and its size.
  void Step(double* parameters, const std::vector<double>& gradient_sum, int batch_count) {
    const double rate = rate_;
    const double mean = 1.0 / batch_count;
    const int count = static_cast<int>(gradient_sum.size());
    if (options_.optimizer == Optimizer::kSgd) {
      if (options_.momentum == 0.0) {
        for (int k = 0; k < count; ++k) parameters[k] -= rate * mean * gradient_sum[k];
      } else {
        for (int k = 0; k < count; ++k) {
          first_moment_[k] = options_.momentum * first_moment_[k] - rate * mean * gradient_sum[k];
          parameters[k] += first_moment_[k];
        }
      }
      return;
    }
    const double beta1 = options_.adam_beta1;
    const double beta2 = options_.adam_beta2;
    // beta^t by repeated products rather than std::pow: exact arithmetic, same bits everywhere.
    beta1_power_ *= beta1;
    beta2_power_ *= beta2;
    const double correction1 = 1.0 / (1.0 - beta1_power_);
    const double correction2 = 1.0 / (1.0 - beta2_power_);
    for (int k = 0; k < count; ++k) {
      const double g = mean * gradient_sum[k];
      first_moment_[k] = beta1 * first_moment_[k] + (1.0 - beta1) * g;
      second_moment_[k] = beta2 * second_moment_[k] + (1.0 - beta2) * g * g;
      parameters[k] -= rate * first_moment_[k] * correction1 /
                       (std::sqrt(second_moment_[k] * correction2) + options_.adam_epsilon);
    }
  }

  // After each epoch: the decayed step size.
  void EndEpoch() { rate_ *= options_.learning_rate_decay; }

 private:
  const TrainOptions& options_;
  double rate_;
  std::vector<double> first_moment_;   // SGD: velocity; Adam: m
  std::vector<double> second_moment_;  // Adam: v
  double beta1_power_ = 1.0;
  double beta2_power_ = 1.0;
};

void RequireInRange(bool ok, const char* name, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument(std::string("TrainOptions.") + name + " must be " + expected +
                                ", got " + std::to_string(value));
  }
}

}  // namespace

const char* ActivationName(Activation activation) {
  switch (activation) {
    case Activation::kBinarySigmoid:
      return "binary_sigmoid";
    case Activation::kTanh:
      return "tanh";
    case Activation::kRelu:
      return "relu";
    case Activation::kLinear:
      return "linear";
  }
  throw std::invalid_argument("unknown activation " + std::to_string(static_cast<int>(activation)));
}

Activation ActivationFromName(const std::string& name) {
  for (Activation a : kActivations) {
    if (name == ActivationName(a)) return a;
  }
  throw std::invalid_argument("activation must be one of binary_sigmoid, tanh, relu, linear; got '" +
                              name + "'");
}

Interval TargetInterval(Activation output_activation) {
  switch (output_activation) {
    case Activation::kBinarySigmoid:
    case Activation::kRelu:
      return {0.1, 0.9};
    case Activation::kTanh:
      return {-0.9, 0.9};
    case Activation::kLinear:
      return {-1.0, 1.0};
  }
  throw std::invalid_argument("unknown activation " +
                              std::to_string(static_cast<int>(output_activation)));
}

const char* OptimizerName(Optimizer optimizer) {
  switch (optimizer) {
    case Optimizer::kSgd:
      return "sgd";
    case Optimizer::kAdam:
      return "adam";
  }
  throw std::invalid_argument("unknown optimizer " + std::to_string(static_cast<int>(optimizer)));
}

Optimizer OptimizerFromName(const std::string& name) {
  for (Optimizer o : kOptimizers) {
    if (name == OptimizerName(o)) return o;
  }
  throw std::invalid_argument("optimizer must be sgd or adam, got '" + name + "'");
}

const char* TrainStatusName(TrainStatus status) {
  switch (status) {
    case TrainStatus::kHitMaxEpochs:
      return "hit_max_epochs";
    case TrainStatus::kCostTooSmall:
      return "cost_too_small";
    case TrainStatus::kValidationStalled:
      return "validation_stalled";
    case TrainStatus::kDiverged:
      return "diverged";
  }
  throw std::invalid_argument("unknown status " + std::to_string(static_cast<int>(status)));
}

Mlp::Mlp(std::vector<int> layer_sizes, std::vector<Activation> activations, std::uint64_t seed)
    : layer_sizes_(std::move(layer_sizes)), activations_(std::move(activations)) {
  if (layer_sizes_.size() < 2) {
    throw std::invalid_argument("layer_sizes must have at least 2 entries (inputs, outputs), got " +
                                std::to_string(layer_sizes_.size()));
  }
  for (std::size_t l = 0; l < layer_sizes_.size(); ++l) {
    if (layer_sizes_[l] < 1) {
      throw std::invalid_argument("layer_sizes[" + std::to_string(l) + "] must be >= 1, got " +
                                  std::to_string(layer_sizes_[l]));
    }
  }
  if (activations_.size() + 1 != layer_sizes_.size()) {
    throw std::invalid_argument("activations must have one entry per layer of weights (" +
                                std::to_string(layer_sizes_.size() - 1) + "), got " +
                                std::to_string(activations_.size()));
  }
  for (std::size_t l = 0; l < activations_.size(); ++l) {
    ActivationName(activations_[l]);  // throws on a value outside the enum
  }
  std::int64_t parameter_total = 0;
  for (int l = 0; l + 1 < static_cast<int>(layer_sizes_.size()); ++l) {
    parameter_total += std::int64_t{layer_sizes_[l + 1]} * (std::int64_t{layer_sizes_[l]} + 1);
    if (parameter_total > kMaxParameterCount) {
      throw std::invalid_argument("layer_sizes give more than " +
                                  std::to_string(kMaxParameterCount) + " parameters");
    }
  }
  int parameters = 0;
  unit_offsets_.push_back(0);
  for (int l = 0; l < layer_count(); ++l) {
    weight_offsets_.push_back(parameters);
    parameters += layer_sizes_[l + 1] * (layer_sizes_[l] + 1);
    unit_offsets_.push_back(unit_offsets_.back() + layer_sizes_[l]);
  }
  unit_offsets_.push_back(unit_offsets_.back() + output_size());
  parameters_.assign(parameters, 0.0);
  input_map_ = IdentityMap(input_size());
  output_map_ = IdentityMap(output_size());
  InitializeWeights(seed);
}

void Mlp::InitializeWeights(std::uint64_t seed) {
  DeterministicRandom random(seed);
  for (int l = 0; l < layer_count(); ++l) {
    const int n_in = layer_sizes_[l];
    const int n_out = layer_sizes_[l + 1];
    const double limit = activations_[l] == Activation::kRelu
                             ? std::sqrt(6.0 / n_in)
                             : std::sqrt(6.0 / (n_in + n_out));
    double* weights = parameters_.data() + weight_offsets_[l];
    for (int k = 0; k < n_in * n_out; ++k) weights[k] = random.Uniform(-limit, limit);
    std::fill(weights + n_in * n_out, weights + n_in * n_out + n_out, 0.0);
  }
}

void Mlp::set_parameters(const std::vector<double>& parameters) {
  if (parameters.size() != parameters_.size()) {
    throw std::invalid_argument("parameters must have " + std::to_string(parameters_.size()) +
                                " entries, got " + std::to_string(parameters.size()));
  }
  parameters_ = parameters;
}

int Mlp::weights_offset(int layer) const {
  if (layer < 0 || layer >= layer_count()) {
    throw std::out_of_range("layer must be 0 .. " + std::to_string(layer_count() - 1) + ", got " +
                            std::to_string(layer));
  }
  return weight_offsets_[layer];
}

int Mlp::biases_offset(int layer) const {
  return weights_offset(layer) + layer_sizes_[layer] * layer_sizes_[layer + 1];
}

void Mlp::set_input_map(AffineMap map) {
  RequireMap(map, input_size(), "input_map");
  input_map_ = std::move(map);
}

void Mlp::set_output_map(AffineMap map) {
  RequireMap(map, output_size(), "output_map");
  output_map_ = std::move(map);
}

MlpWorkspace::MlpWorkspace(const Mlp& net)
    : values(net.unit_count(), 0.0), deltas(net.unit_count(), 0.0) {}

void FitScaling(Mlp& net, const Examples& examples, const ScalingOptions& options) {
  RequireExamples(net, examples, "scaling");
  const auto fit = [&](const std::vector<double>& data, int width, Interval interval) {
    AffineMap map = IdentityMap(width);
    for (int i = 0; i < width; ++i) {
      double low = data[i], high = data[i];
      for (int n = 1; n < examples.count; ++n) {
        low = std::min(low, data[n * width + i]);
        high = std::max(high, data[n * width + i]);
      }
      if (high > low) map.scale[i] = (interval.high - interval.low) / (high - low);
      map.offset[i] = high > low ? interval.low - map.scale[i] * low
                                 : 0.5 * (interval.low + interval.high) - low;
    }
    return map;
  };
  net.set_input_map(fit(examples.inputs, net.input_size(), options.input_interval));
  net.set_output_map(
      fit(examples.targets, net.output_size(), TargetInterval(net.activations().back())));
}

Examples ToNetworkUnits(const Mlp& net, const Examples& examples) {
  RequireExamples(net, examples, "scaled");
  Examples scaled;
  scaled.count = examples.count;
  ApplyMap(net.input_map(), examples.inputs, &scaled.inputs);
  ApplyMap(net.output_map(), examples.targets, &scaled.targets);
  return scaled;
}

void ForwardNetworkUnits(const Mlp& net, MlpWorkspace& workspace, const double* network_input) {
  RequireWorkspace(net, workspace);
  std::copy(network_input, network_input + net.input_size(), workspace.values.begin());
  Propagate(net, workspace);
}

void Forward(const Mlp& net, MlpWorkspace& workspace, const double* input, double* output) {
  RequireWorkspace(net, workspace);
  const AffineMap& in = net.input_map();
  for (int i = 0; i < net.input_size(); ++i) {
    workspace.values[i] = in.scale[i] * input[i] + in.offset[i];
  }
  Propagate(net, workspace);
  const AffineMap& out = net.output_map();
  const double* h = workspace.values.data() + net.unit_offset(net.layer_count());
  for (int k = 0; k < net.output_size(); ++k) output[k] = (h[k] - out.offset[k]) / out.scale[k];
}

void ForwardBatch(const Mlp& net, const double* inputs, int count, double* outputs) {
  MlpWorkspace workspace(net);
  for (int n = 0; n < count; ++n) {
    Forward(net, workspace, inputs + n * net.input_size(), outputs + n * net.output_size());
  }
}

double AccumulateGradient(const Mlp& net, MlpWorkspace& workspace, const double* network_input,
                          const double* network_target, double* gradient) {
  ForwardNetworkUnits(net, workspace, network_input);
  const std::vector<int>& sizes = net.layer_sizes();
  const int last = net.layer_count();
  double* values = workspace.values.data();
  double* deltas = workspace.deltas.data();
  double* output_deltas = deltas + net.unit_offset(last);
  const double* outputs = values + net.unit_offset(last);
  double cost = 0.0;
  for (int k = 0; k < net.output_size(); ++k) {
    output_deltas[k] = outputs[k] - network_target[k];
    cost += output_deltas[k] * output_deltas[k];
  }
  MultiplyByDerivative(net.activations()[last - 1], outputs, output_deltas, net.output_size());
  const double* parameters = net.parameters().data();
  for (int l = last - 1; l >= 0; --l) {
    const int n_in = sizes[l];
    const int n_out = sizes[l + 1];
    const double* in = values + net.unit_offset(l);
    const double* delta = deltas + net.unit_offset(l + 1);
    const double* weights = parameters + net.weights_offset(l);
    double* weight_gradient = gradient + net.weights_offset(l);
    double* bias_gradient = weight_gradient + n_in * n_out;
    // delta[j] is read once per row: the compiler cannot know that the gradient does not
    // alias it, and would otherwise reload it for every term instead of vectorising.
    for (int j = 0; j < n_out; ++j) {
      const double delta_j = delta[j];
      double* row = weight_gradient + j * n_in;
      for (int i = 0; i < n_in; ++i) row[i] += delta_j * in[i];
      bias_gradient[j] += delta_j;
    }
    if (l == 0) break;
    double* in_delta = deltas + net.unit_offset(l);
    std::fill(in_delta, in_delta + n_in, 0.0);
    for (int j = 0; j < n_out; ++j) {
      const double delta_j = delta[j];
      const double* row = weights + j * n_in;
      for (int i = 0; i < n_in; ++i) in_delta[i] += row[i] * delta_j;
    }
    MultiplyByDerivative(net.activations()[l - 1], in, in_delta, n_in);
  }
  return 0.5 * cost;
}

double Cost(const Mlp& net, const Examples& examples) {
  RequireExamples(net, examples, "cost");
  MlpWorkspace workspace(net);
  return CostInNetworkUnits(net, workspace, ToNetworkUnits(net, examples));
}

double CostGradient(const Mlp& net, const Examples& examples, std::vector<double>* gradient) {
  RequireExamples(net, examples, "gradient");
  const Examples scaled = ToNetworkUnits(net, examples);
  MlpWorkspace workspace(net);
  gradient->assign(net.parameter_count(), 0.0);
  double cost = 0.0;
  for (int n = 0; n < scaled.count; ++n) {
    cost += AccumulateGradient(net, workspace, scaled.inputs.data() + n * net.input_size(),
                               scaled.targets.data() + n * net.output_size(), gradient->data());
  }
  for (double& g : *gradient) g /= scaled.count;
  return cost / scaled.count;
}

void TrainOptions::Validate() const {
  OptimizerName(optimizer);  // throws on a value outside the enum
  RequireInRange(learning_rate > 0.0 && std::isfinite(learning_rate), "learning_rate",
                 learning_rate, "positive and finite");
  RequireInRange(learning_rate_decay > 0.0 && learning_rate_decay <= 1.0, "learning_rate_decay",
                 learning_rate_decay, "in (0, 1]");
  RequireInRange(batch_size >= 1, "batch_size", batch_size, ">= 1");
  RequireInRange(momentum >= 0.0 && momentum < 1.0, "momentum", momentum, "in [0, 1)");
  RequireInRange(adam_beta1 >= 0.0 && adam_beta1 < 1.0, "adam_beta1", adam_beta1, "in [0, 1)");
  RequireInRange(adam_beta2 >= 0.0 && adam_beta2 < 1.0, "adam_beta2", adam_beta2, "in [0, 1)");
  RequireInRange(adam_epsilon > 0.0 && std::isfinite(adam_epsilon), "adam_epsilon", adam_epsilon,
                 "positive and finite");
  RequireInRange(max_epochs >= 0, "max_epochs", max_epochs, ">= 0");
  RequireInRange(cost_tolerance >= 0.0 && std::isfinite(cost_tolerance), "cost_tolerance",
                 cost_tolerance, ">= 0 and finite");
  RequireInRange(validation_patience >= 0, "validation_patience", validation_patience, ">= 0");
}

TrainSummary Train(Mlp& net, const Examples& training, const TrainOptions& options,
                   const Examples* validation) {
  options.Validate();
  RequireExamples(net, training, "training");
  if (validation != nullptr) RequireExamples(net, *validation, "validation");
  const Examples train_set = ToNetworkUnits(net, training);
  const Examples validation_set =
      validation != nullptr ? ToNetworkUnits(net, *validation) : Examples{};
  const bool early_stopping = validation != nullptr && options.validation_patience > 0;
  const int n_in = net.input_size();
  const int n_out = net.output_size();

  MlpWorkspace workspace(net);
  TrainSummary summary;
  summary.initial_cost = CostInNetworkUnits(net, workspace, train_set);
  if (validation != nullptr) {
    summary.initial_validation_cost = CostInNetworkUnits(net, workspace, validation_set);
  }

  std::vector<int> order(train_set.count);
  std::iota(order.begin(), order.end(), 0);
  DeterministicRandom random(options.seed);
  Stepper stepper(options, net.parameter_count());
  std::vector<double> gradient(net.parameter_count());
  // Parameters to fall back on: the best validation epoch's with early stopping, else the
  // last epoch that ended with a finite cost.
  std::vector<double> kept = net.parameters();
  double best_validation_cost = summary.initial_validation_cost;
  int kept_epoch = -1;

  for (int epoch = 0; epoch < options.max_epochs; ++epoch) {
    if (options.shuffle) random.Shuffle(order.data(), order.size());
    for (int start = 0; start < train_set.count; start += options.batch_size) {
      const int end = std::min(start + options.batch_size, train_set.count);
      std::fill(gradient.begin(), gradient.end(), 0.0);
      for (int b = start; b < end; ++b) {
        AccumulateGradient(net, workspace, train_set.inputs.data() + order[b] * n_in,
                           train_set.targets.data() + order[b] * n_out, gradient.data());
      }
      stepper.Step(net.mutable_parameters(), gradient, end - start);
    }
    stepper.EndEpoch();
    const double cost = CostInNetworkUnits(net, workspace, train_set);
    summary.cost_per_epoch.push_back(cost);
    summary.epochs = epoch + 1;
    if (!std::isfinite(cost)) {
      summary.status = TrainStatus::kDiverged;
      break;
    }
    if (validation != nullptr) {
      summary.validation_cost_per_epoch.push_back(
          CostInNetworkUnits(net, workspace, validation_set));
    }
    if (!early_stopping) {
      kept = net.parameters();
      kept_epoch = epoch;
    } else if (summary.validation_cost_per_epoch.back() < best_validation_cost) {
      best_validation_cost = summary.validation_cost_per_epoch.back();
      kept = net.parameters();
      kept_epoch = epoch;
    } else if (epoch - kept_epoch >= options.validation_patience) {
      summary.status = TrainStatus::kValidationStalled;
      break;
    }
    if (cost <= options.cost_tolerance) {
      summary.status = TrainStatus::kCostTooSmall;
      break;
    }
  }

  net.set_parameters(kept);
  summary.best_epoch = kept_epoch;
  summary.final_cost = kept_epoch >= 0 ? summary.cost_per_epoch[kept_epoch] : summary.initial_cost;
  if (validation != nullptr) {
    summary.final_validation_cost = kept_epoch >= 0
                                        ? summary.validation_cost_per_epoch[kept_epoch]
                                        : summary.initial_validation_cost;
  }
  return summary;
}

}  // namespace violinhand

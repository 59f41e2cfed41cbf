// Fixed-topology fully connected networks (multilayer perceptrons) trained by
// backpropagation: the networks of the paper's section 6 that learn the wrist state from
// the active fingertips, and any larger network built from the same parts.
//
// A network maps an input x (data units, e.g. metres) to an output y (data units):
//   u   = input_scale * x + input_offset          (per feature; network units)
//   h_0 = u
//   h_{l+1} = f_l(W_l h_l + b_l),  l = 0..L-1     (W_l: n_{l+1} x n_l, b_l: n_{l+1})
//   y   = (h_L - output_offset) / output_scale    (per feature)
// Training works in network units: a target y becomes t = output_scale * y + output_offset,
// and the cost of a set of N examples is the mean per-example squared error
//   E = (1/N) sum_n 1/2 |h_L(x_n) - t_n|^2,
// the quantity classical backpropagation descends (Rumelhart, Hinton, Williams 1986), so a
// learning rate means the same as in the paper (0.04, section 6.2).
//
// Saved format (written and read by python/violinhand/mlp_io.py; an .npz that plain numpy
// reads, no pickles). Format version 2; for each network called <name>:
//   "format_version"             int64 scalar, 2
//   "<name>/layer_sizes"         int64 (L+1,): n_0 (inputs) .. n_L (outputs)
//   "<name>/activations"         str (L,): "binary_sigmoid" | "tanh" | "relu" | "linear"
//   "<name>/layer<l>/weights"    float64 (n_{l+1}, n_l), l = 0..L-1: W_l above, row j
//                                holds the weights into unit j of layer l+1
//   "<name>/layer<l>/biases"     float64 (n_{l+1},)
//   "<name>/input_scale"         float64 (n_0,)
//   "<name>/input_offset"        float64 (n_0,)
//   "<name>/output_scale"        float64 (n_L,)
//   "<name>/output_offset"       float64 (n_L,)
// and, optionally, attributes saying how a user reads the networks' numbers:
//   "attributes/<key>"           str scalar (the wrist networks': "wrist_position")
// Version 1, still read, is version 2 without attributes.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace violinhand {

/// The nonlinearity f of one layer of units.
enum class Activation : int {
  kBinarySigmoid = 0,  ///< 1 / (1 + e^-x), range (0, 1): the paper's (section 6.2)
  kTanh = 1,           ///< tanh x, range (-1, 1)
  kRelu = 2,           ///< max(0, x)
  kLinear = 3,         ///< x
};

/// The activation's name in the saved format and in Python: "binary_sigmoid", "tanh",
/// "relu", "linear".
const char* ActivationName(Activation activation);

/// Inverse of ActivationName; throws std::invalid_argument naming an unknown name.
Activation ActivationFromName(const std::string& name);

/// A closed interval [low, high].
struct Interval {
  double low = 0.0;
  double high = 0.0;
};

/// Where FitScaling puts the targets' range in network units, for a given output activation:
/// binary sigmoid [0.1, 0.9] (its range (0, 1) less a margin where the slope o(1 - o) is
/// still >= 0.09; a target of exactly 0 or 1 would need infinite weights); tanh [-0.9, 0.9]
/// (slope >= 0.19); ReLU [0.1, 0.9] (clear of the kink at 0); linear [-1, 1].
Interval TargetInterval(Activation output_activation);

/// Per-feature affine map u_i = scale_i * x_i + offset_i.
struct AffineMap {
  std::vector<double> scale;
  std::vector<double> offset;
};

/// A set of examples, row-major, in data units.
struct Examples {
  int count = 0;
  std::vector<double> inputs;   ///< (count, input size)
  std::vector<double> targets;  ///< (count, output size)
};

/// Most parameters a network may have: 2^26 (512 MiB of weights, and as much again for the
/// gradient and Adam's moments), thousands of times the largest network the project trains;
/// it keeps the parameter count and every offset within an int.
constexpr std::int64_t kMaxParameterCount = std::int64_t{1} << 26;

/// A network: topology, parameters and the two scalings. Evaluation scratch lives in
/// MlpWorkspace, so one network can be evaluated from several threads at once.
class Mlp {
 public:
  /// `layer_sizes`: n_0 (inputs) .. n_L (outputs), at least two entries, each >= 1.
  /// `activations`: f_0 .. f_{L-1}, one per layer of weights (L entries). Weights start random
  /// from `seed` (InitializeWeights), biases at zero, both scalings at the identity.
  /// Throws std::invalid_argument on a bad topology or one with more than kMaxParameterCount
  /// parameters.
  Mlp(std::vector<int> layer_sizes, std::vector<Activation> activations, std::uint64_t seed = 0);

  /// Draws every weight uniformly from [-a, a] and sets the biases to zero. Layers into ReLU
  /// units use He's a = sqrt(6 / n_in) (He et al. 2015), others Glorot's
  /// a = sqrt(6 / (n_in + n_out)) (Glorot and Bengio 2010). Uniform rather than normal draws
  /// keep the weights free of libm transcendentals, so a seed gives the same bits everywhere.
  void InitializeWeights(std::uint64_t seed);

  int input_size() const { return layer_sizes_.front(); }
  int output_size() const { return layer_sizes_.back(); }
  /// L, the number of layers of weights.
  int layer_count() const { return static_cast<int>(activations_.size()); }
  const std::vector<int>& layer_sizes() const { return layer_sizes_; }
  const std::vector<Activation>& activations() const { return activations_; }

  /// Every weight and bias, flat and contiguous: for l = 0..L-1, W_l (n_{l+1} x n_l,
  /// row-major) then b_l (n_{l+1}).
  const std::vector<double>& parameters() const { return parameters_; }
  double* mutable_parameters() { return parameters_.data(); }
  int parameter_count() const { return static_cast<int>(parameters_.size()); }
  /// Throws std::invalid_argument unless `parameters` has parameter_count() entries.
  void set_parameters(const std::vector<double>& parameters);

  /// Offsets of W_layer and b_layer in parameters(), layer = 0..L-1. Throws
  /// std::out_of_range outside.
  int weights_offset(int layer) const;
  int biases_offset(int layer) const;

  /// Total number of units, sum of n_l over l = 0..L, and where layer l's units start.
  int unit_count() const { return unit_offsets_.back(); }
  int unit_offset(int l) const { return unit_offsets_[l]; }

  /// Data -> network units for inputs (n_0 entries) and targets (n_L entries). Setters throw
  /// std::invalid_argument on a wrong size or a zero or non-finite entry.
  const AffineMap& input_map() const { return input_map_; }
  const AffineMap& output_map() const { return output_map_; }
  void set_input_map(AffineMap map);
  void set_output_map(AffineMap map);

 private:
  std::vector<int> layer_sizes_;
  std::vector<Activation> activations_;
  std::vector<int> weight_offsets_;  // per layer of weights
  std::vector<int> unit_offsets_;    // per layer of units, plus the total
  std::vector<double> parameters_;
  AffineMap input_map_;
  AffineMap output_map_;
};

/// Scratch for Forward and AccumulateGradient: every layer's unit values and back-propagated
/// errors. Made once per network (and thread), then reused without allocating.
struct MlpWorkspace {
  explicit MlpWorkspace(const Mlp& net);
  std::vector<double> values;  ///< h_0 .. h_L concatenated (Mlp::unit_offset)
  std::vector<double> deltas;  ///< dE/d(W_l h_l + b_l), laid out as h_{l+1}; h_0's part unused
};

/// Options of FitScaling.
struct ScalingOptions {
  /// Each input feature's range over the examples is mapped onto this interval.
  Interval input_interval{-1.0, 1.0};
};

/// Fits both maps to the examples' per-feature ranges: inputs onto options.input_interval,
/// targets onto TargetInterval(output activation). A constant feature is only shifted, onto
/// the interval's centre. Throws std::invalid_argument on sizes that do not fit the network
/// or an empty set.
void FitScaling(Mlp& net, const Examples& examples, const ScalingOptions& options = {});

/// One example: `input` (n_0, data units) -> `output` (n_L, data units). Does not allocate.
void Forward(const Mlp& net, MlpWorkspace& workspace, const double* input, double* output);

/// Forward for `count` examples: `inputs` (count, n_0) -> `outputs` (count, n_L), row-major.
void ForwardBatch(const Mlp& net, const double* inputs, int count, double* outputs);

/// The examples in network units: inputs through input_map, targets through output_map.
/// Throws std::invalid_argument on sizes that do not fit or an empty set.
Examples ToNetworkUnits(const Mlp& net, const Examples& examples);

/// Network units: sets workspace.values from `network_input` (n_0, already scaled) through
/// h_L, which is left at workspace.values[net.unit_offset(L)].
void ForwardNetworkUnits(const Mlp& net, MlpWorkspace& workspace, const double* network_input);

/// Backpropagation of one example in network units: adds the gradient of
/// 1/2 |h_L - network_target|^2 with respect to parameters() to `gradient`
/// (parameter_count() entries, same layout) and returns that cost.
double AccumulateGradient(const Mlp& net, MlpWorkspace& workspace, const double* network_input,
                          const double* network_target, double* gradient);

/// E over the examples (see the top of this file), network units. Throws
/// std::invalid_argument on sizes that do not fit or an empty set.
double Cost(const Mlp& net, const Examples& examples);

/// E and its gradient dE/d(parameters()); `gradient` is resized to parameter_count().
double CostGradient(const Mlp& net, const Examples& examples, std::vector<double>* gradient);

/// Update rule of Train.
enum class Optimizer : int {
  kSgd = 0,   ///< p -= rate * g, or with momentum m: v = m v - rate g, p += v
  kAdam = 1,  ///< Kingma and Ba (2015), with bias correction
};

/// "sgd" or "adam", and back (std::invalid_argument on an unknown name).
const char* OptimizerName(Optimizer optimizer);
Optimizer OptimizerFromName(const std::string& name);

struct TrainOptions {
  Optimizer optimizer = Optimizer::kSgd;
  /// Step size on the gradient of the batch's E. 0.04 is the paper's (section 6.2) for online
  /// SGD; Adam's usual value is 1e-3.
  double learning_rate = 0.04;
  /// The step size is multiplied by this after every epoch (1: constant), in (0, 1]. On
  /// targets with noise in them (the wrist networks' labels, README "How good") a constant
  /// step keeps the parameters wandering at the noise's level; a decaying one lets them settle.
  double learning_rate_decay = 1.0;
  /// Examples per update; 1 is online learning, as in the paper. The last batch of an epoch
  /// may be smaller; each batch's gradient is its mean.
  int batch_size = 1;
  /// SGD only; 0 is plain gradient descent.
  double momentum = 0.0;
  /// Adam's decay rates of the first and second moment estimates, and the denominator's
  /// guard: the paper's defaults (Kingma and Ba 2015, algorithm 1).
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double adam_epsilon = 1e-8;
  int max_epochs = 100;
  /// Visit the examples in a new random order every epoch (seeded by `seed`).
  bool shuffle = true;
  std::uint64_t seed = 0;
  /// Stop once the training cost E after an epoch is <= this.
  double cost_tolerance = 0.0;
  /// Early stopping, with validation examples and patience p > 0: stop once the validation
  /// cost has not improved on its best (the initial parameters' included) for p epochs. The
  /// network then ends with the parameters of the best validation epoch, whatever the status.
  int validation_patience = 0;

  /// Throws std::invalid_argument naming the first field out of its range.
  void Validate() const;
};

enum class TrainStatus : int {
  kHitMaxEpochs = 0,       ///< ran max_epochs
  kCostTooSmall = 1,       ///< training cost <= cost_tolerance
  kValidationStalled = 2,  ///< no validation improvement for validation_patience epochs
  kDiverged = 3,           ///< the cost became non-finite; the last finite epoch's parameters kept
};

/// "hit_max_epochs", "cost_too_small", "validation_stalled", "diverged".
const char* TrainStatusName(TrainStatus status);

struct TrainSummary {
  TrainStatus status = TrainStatus::kHitMaxEpochs;
  int epochs = 0;  ///< epochs run
  /// E on the training examples before training, and for the parameters the network holds
  /// at the end (those after epoch best_epoch).
  double initial_cost = 0.0;
  double final_cost = 0.0;
  /// The same on the validation examples; NaN without them.
  double initial_validation_cost = std::numeric_limits<double>::quiet_NaN();
  double final_validation_cost = std::numeric_limits<double>::quiet_NaN();
  /// After each epoch run (epochs entries); the validation curve is empty without
  /// validation examples.
  std::vector<double> cost_per_epoch;
  std::vector<double> validation_cost_per_epoch;
  /// The epoch whose parameters the network holds at the end, an index into the curves: the
  /// last one without early stopping, the last finite one if it diverged, the best validation
  /// one with early stopping; -1 for the parameters before training.
  int best_epoch = -1;
};

/// Trains the network on `training` (and watches `validation`, if given) with the network's
/// current scalings (call FitScaling first). Deterministic: the same network, examples and
/// options give the same parameters bit for bit. Throws std::invalid_argument on bad options
/// or sizes.
TrainSummary Train(Mlp& net, const Examples& training, const TrainOptions& options = {},
                   const Examples* validation = nullptr);

}  // namespace violinhand

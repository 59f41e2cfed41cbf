#include <pybind11/stl.h>

#include <optional>
#include <tuple>

#include "bindings.hpp"
#include "violinhand/mlp.hpp"

namespace violinhand::bindings {

namespace {

using Int64Array = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

// "(N, 3)" for {-1, 3}: the shape an error message expects.
std::string ExpectedShape(const std::vector<py::ssize_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    text += (i ? ", " : "") + (shape[i] < 0 ? std::string("N") : std::to_string(shape[i]));
  }
  return text + (shape.size() == 1 ? ",)" : ")");
}

// Checks an array's shape (-1 = any size) and finiteness, and copies it row-major.
std::vector<double> CopyChecked(const DoubleArray& array, const char* name,
                                const std::vector<py::ssize_t>& shape) {
  RequireShape(array, name, shape, ExpectedShape(shape).c_str());
  RequireFinite(array, name);
  return std::vector<double>(array.data(), array.data() + array.size());
}

Examples ToExamples(const Mlp& net, const DoubleArg& x_arg, const DoubleArg& y_arg,
                    const char* x_name, const char* y_name) {
  const DoubleArray x = Doubles(x_arg, x_name);
  const DoubleArray y = Doubles(y_arg, y_name);
  Examples examples;
  examples.inputs = CopyChecked(x, x_name, {-1, net.input_size()});
  examples.count = static_cast<int>(x.shape(0));
  examples.targets = CopyChecked(y, y_name, {x.shape(0), net.output_size()});
  return examples;
}

DoubleArray ToArray1(const double* data, py::ssize_t count) {
  DoubleArray out({count});
  std::copy(data, data + count, out.mutable_data());
  return out;
}

DoubleArray ToArray1(const std::vector<double>& values) {
  return ToArray1(values.data(), static_cast<py::ssize_t>(values.size()));
}

py::dict ToArrays(const Mlp& net) {
  py::dict arrays;
  Int64Array sizes({static_cast<py::ssize_t>(net.layer_sizes().size())});
  std::copy(net.layer_sizes().begin(), net.layer_sizes().end(), sizes.mutable_data());
  arrays["layer_sizes"] = sizes;
  py::list names;
  for (Activation a : net.activations()) names.append(ActivationName(a));
  arrays["activations"] = py::module_::import("numpy").attr("array")(names, "str");
  for (int l = 0; l < net.layer_count(); ++l) {
    const py::ssize_t n_in = net.layer_sizes()[l];
    const py::ssize_t n_out = net.layer_sizes()[l + 1];
    DoubleArray weights({n_out, n_in});
    const double* w = net.parameters().data() + net.weights_offset(l);
    std::copy(w, w + n_out * n_in, weights.mutable_data());
    const std::string layer = "layer" + std::to_string(l) + "/";
    arrays[py::str(layer + "weights")] = weights;
    arrays[py::str(layer + "biases")] = ToArray1(net.parameters().data() + net.biases_offset(l), n_out);
  }
  arrays["input_scale"] = ToArray1(net.input_map().scale);
  arrays["input_offset"] = ToArray1(net.input_map().offset);
  arrays["output_scale"] = ToArray1(net.output_map().scale);
  arrays["output_offset"] = ToArray1(net.output_map().offset);
  return arrays;
}

py::object Entry(const py::dict& arrays, const std::string& key) {
  if (!arrays.contains(key)) throw std::invalid_argument("arrays has no entry '" + key + "'");
  return arrays[py::str(key)];
}

std::vector<double> EntryValues(const py::dict& arrays, const std::string& key,
                                const std::vector<py::ssize_t>& shape) {
  const std::string name = "arrays['" + key + "']";
  return CopyChecked(Doubles(DoubleArg{Entry(arrays, key)}, name.c_str()), name.c_str(), shape);
}

Mlp FromArrays(const py::dict& arrays) {
  const IntArray sizes_array = Ints(IntArg{Entry(arrays, "layer_sizes")}, "arrays['layer_sizes']");
  if (sizes_array.ndim() != 1) {
    throw std::invalid_argument("arrays['layer_sizes'] must be a 1-D integer array");
  }
  const std::vector<int> sizes(sizes_array.data(), sizes_array.data() + sizes_array.size());
  std::vector<Activation> activations;
  for (const py::handle name : Entry(arrays, "activations")) {
    activations.push_back(ActivationFromName(py::cast<std::string>(py::str(name))));
  }
  Mlp net(sizes, activations);
  std::vector<double> parameters(net.parameter_count());
  for (int l = 0; l < net.layer_count(); ++l) {
    const std::string layer = "layer" + std::to_string(l) + "/";
    const std::vector<double> w = EntryValues(arrays, layer + "weights", {sizes[l + 1], sizes[l]});
    const std::vector<double> b = EntryValues(arrays, layer + "biases", {sizes[l + 1]});
    std::copy(w.begin(), w.end(), parameters.begin() + net.weights_offset(l));
    std::copy(b.begin(), b.end(), parameters.begin() + net.biases_offset(l));
  }
  net.set_parameters(parameters);
  net.set_input_map({EntryValues(arrays, "input_scale", {sizes.front()}),
                     EntryValues(arrays, "input_offset", {sizes.front()})});
  net.set_output_map({EntryValues(arrays, "output_scale", {sizes.back()}),
                      EntryValues(arrays, "output_offset", {sizes.back()})});
  return net;
}

std::string Topology(const Mlp& net) {
  std::string text;
  for (std::size_t l = 0; l < net.layer_sizes().size(); ++l) {
    text += (l ? "-" : "") + std::to_string(net.layer_sizes()[l]);
  }
  return text;
}

}  // namespace

void BindMlp(py::module_& m) {
  py::class_<TrainSummary>(m, "MlpTrainSummary",
                           "What Mlp.train did. Costs are E = mean over examples of "
                           "1/2 |output - target|^2 in network units (after output scaling).")
      .def_property_readonly("status", [](const TrainSummary& s) { return TrainStatusName(s.status); },
                             "'hit_max_epochs', 'cost_too_small', 'validation_stalled' or 'diverged'.")
      .def_readonly("epochs", &TrainSummary::epochs, "Epochs run.")
      .def_readonly("initial_cost", &TrainSummary::initial_cost)
      .def_readonly("final_cost", &TrainSummary::final_cost,
                    "Cost of the parameters the network holds now (those after best_epoch).")
      .def_readonly("initial_validation_cost", &TrainSummary::initial_validation_cost,
                    "NaN without validation examples.")
      .def_readonly("final_validation_cost", &TrainSummary::final_validation_cost)
      .def_readonly("best_epoch", &TrainSummary::best_epoch,
                    "Epoch whose parameters were kept, an index into the curves; -1: the initial ones.")
      .def_property_readonly("cost_per_epoch",
                             [](const TrainSummary& s) { return ToArray1(s.cost_per_epoch); },
                             "Training cost after each epoch, (epochs,).")
      .def_property_readonly(
          "validation_cost_per_epoch",
          [](const TrainSummary& s) { return ToArray1(s.validation_cost_per_epoch); },
          "Validation cost after each epoch, (epochs,); (0,) without validation examples.")
      .def("__repr__", [](const TrainSummary& s) {
        return "MlpTrainSummary(status='" + std::string(TrainStatusName(s.status)) +
               "', epochs=" + std::to_string(s.epochs) + ", initial_cost=" +
               std::to_string(s.initial_cost) + ", final_cost=" + std::to_string(s.final_cost) + ")";
      });

  const TrainOptions defaults;
  py::class_<Mlp>(m, "Mlp",
                  "A fully connected network: u = input_scale * x + input_offset, "
                  "h[l+1] = f_l(W_l h[l] + b_l), y = (h[L] - output_offset) / output_scale.")
      .def(py::init([](const std::vector<int>& layer_sizes,
                       const std::vector<std::string>& activations, std::uint64_t seed) {
             std::vector<Activation> parsed;
             for (const std::string& name : activations) parsed.push_back(ActivationFromName(name));
             return Mlp(layer_sizes, parsed, seed);
           }),
           py::arg("layer_sizes"), py::arg("activations"), py::arg("seed") = 0,
           "layer_sizes: inputs, hidden layers..., outputs (e.g. [3, 6, 3]); activations: one of "
           "'binary_sigmoid', 'tanh', 'relu', 'linear' per layer of weights; seed: initial "
           "weights (Glorot or He uniform), biases zero, scalings identity.")
      .def_property_readonly("layer_sizes", &Mlp::layer_sizes)
      .def_property_readonly("activations",
                             [](const Mlp& net) {
                               std::vector<std::string> names;
                               for (Activation a : net.activations())
                                 names.push_back(ActivationName(a));
                               return names;
                             })
      .def_property_readonly("input_size", &Mlp::input_size)
      .def_property_readonly("output_size", &Mlp::output_size)
      .def_property_readonly("parameter_count", &Mlp::parameter_count)
      .def_property(
          "parameters", [](const Mlp& net) { return ToArray1(net.parameters()); },
          [](Mlp& net, const DoubleArg& p) {
            net.set_parameters(
                CopyChecked(Doubles(p, "parameters"), "parameters", {net.parameter_count()}));
          },
          "Every weight and bias, (parameter_count,): per layer W_l row-major (rows = units of "
          "layer l+1), then b_l.")
      .def(
          "forward",
          [](const Mlp& net, const DoubleArg& x_arg) {
            const DoubleArray x = Doubles(x_arg, "x");
            const std::vector<double> inputs = CopyChecked(x, "x", {-1, net.input_size()});
            const py::ssize_t count = x.shape(0);
            DoubleArray out({count, static_cast<py::ssize_t>(net.output_size())});
            double* outputs = out.mutable_data();
            {
              py::gil_scoped_release release;
              ForwardBatch(net, inputs.data(), static_cast<int>(count), outputs);
            }
            return out;
          },
          py::arg("x"), "Outputs (N, output_size) of inputs x (N, input_size), data units.")
      .def(
          "fit_scaling",
          [](Mlp& net, const DoubleArg& x, const DoubleArg& y, double input_low,
             double input_high) {
            FitScaling(net, ToExamples(net, x, y, "x", "y"), ScalingOptions{{input_low, input_high}});
          },
          py::arg("x"), py::arg("y"), py::arg("input_low") = ScalingOptions().input_interval.low,
          py::arg("input_high") = ScalingOptions().input_interval.high,
          "Fit the input map to x's per-feature range (onto [input_low, input_high]) and the "
          "output map to y's (onto [0.1, 0.9] for a sigmoid output, [-0.9, 0.9] tanh, "
          "[0.1, 0.9] ReLU, [-1, 1] linear).")
      .def(
          "cost",
          [](const Mlp& net, const DoubleArg& x, const DoubleArg& y) {
            return Cost(net, ToExamples(net, x, y, "x", "y"));
          },
          py::arg("x"), py::arg("y"),
          "E = mean over examples of 1/2 |output - target|^2, network units.")
      .def(
          "gradient",
          [](const Mlp& net, const DoubleArg& x, const DoubleArg& y) {
            std::vector<double> gradient;
            CostGradient(net, ToExamples(net, x, y, "x", "y"), &gradient);
            return ToArray1(gradient);
          },
          py::arg("x"), py::arg("y"), "dE/d(parameters), (parameter_count,), by backpropagation.")
      .def(
          "train",
          [](Mlp& net, const DoubleArg& x, const DoubleArg& y, int epochs, double learning_rate,
             int batch_size, const std::string& optimizer, double momentum, double adam_beta1,
             double adam_beta2, double adam_epsilon, bool shuffle, std::uint64_t seed,
             double cost_tolerance, int validation_patience,
             const std::optional<std::tuple<DoubleArg, DoubleArg>>& validation) {
            TrainOptions options;
            options.max_epochs = epochs;
            options.learning_rate = learning_rate;
            options.batch_size = batch_size;
            options.optimizer = OptimizerFromName(optimizer);
            options.momentum = momentum;
            options.adam_beta1 = adam_beta1;
            options.adam_beta2 = adam_beta2;
            options.adam_epsilon = adam_epsilon;
            options.shuffle = shuffle;
            options.seed = seed;
            options.cost_tolerance = cost_tolerance;
            options.validation_patience = validation_patience;
            const Examples training = ToExamples(net, x, y, "x", "y");
            std::optional<Examples> held_out;
            if (validation) {
              held_out = ToExamples(net, std::get<0>(*validation), std::get<1>(*validation),
                                    "validation x", "validation y");
            }
            py::gil_scoped_release release;
            return Train(net, training, options, held_out ? &*held_out : nullptr);
          },
          py::arg("x"), py::arg("y"), py::kw_only(), py::arg("epochs") = defaults.max_epochs,
          py::arg("learning_rate") = defaults.learning_rate,
          py::arg("batch_size") = defaults.batch_size,
          py::arg("optimizer") = OptimizerName(defaults.optimizer),
          py::arg("momentum") = defaults.momentum, py::arg("adam_beta1") = defaults.adam_beta1,
          py::arg("adam_beta2") = defaults.adam_beta2,
          py::arg("adam_epsilon") = defaults.adam_epsilon, py::arg("shuffle") = defaults.shuffle,
          py::arg("seed") = defaults.seed, py::arg("cost_tolerance") = defaults.cost_tolerance,
          py::arg("validation_patience") = defaults.validation_patience,
          py::arg("validation") = py::none(),
          "Train on x (N, input_size) -> y (N, output_size), data units, with the current "
          "scalings (call fit_scaling first). Defaults: the paper's online SGD, learning rate "
          "0.04. optimizer 'sgd' or 'adam'; validation: (x, y) to watch, and with "
          "validation_patience > 0 early stopping that keeps the best validation epoch. Same "
          "network, data and options give the same weights bit for bit.")
      .def("to_arrays", &ToArrays,
           "Dict of numpy arrays: layer_sizes (L+1,) int64, activations (L,) str, "
           "layer<l>/weights (n[l+1], n[l]), layer<l>/biases (n[l+1],), input_scale, "
           "input_offset (n[0],), output_scale, output_offset (n[L],).")
      .def_static(
          "from_arrays", &FromArrays, py::arg("arrays"),
          "The network that to_arrays described; ValueError on a missing or misshapen entry.")
      .def("__repr__", [](const Mlp& net) {
        std::string names;
        for (Activation a : net.activations())
          names += (names.empty() ? "" : ", ") + std::string(ActivationName(a));
        return "Mlp(" + Topology(net) + ", [" + names + "])";
      });
}

}  // namespace violinhand::bindings

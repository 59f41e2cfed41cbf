// The wrist networks: the paper's set and the single network, their training examples from
// the training-mode optimisation, and their training. Frames cross as arrays.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <utility>

#include "bindings.hpp"
#include "violinhand/motion/wrist_networks.hpp"

namespace violinhand::bindings {

namespace {

using BoolArray = py::array_t<bool, py::array::c_style | py::array::forcecast>;

// Frames of pad targets (N, 4, 3) with their constrained flags (N, 4), checked.
std::vector<FrameTargets> ToFrames(const DoubleArray& targets, const IntArray& constrained) {
  RequireShape(targets, "targets", {-1, kFingerCount, 3}, "(N, 4, 3)");
  RequireShape(constrained, "constrained", {targets.shape(0), kFingerCount}, "(N, 4)");
  RequireFinite(targets, "targets");
  std::vector<FrameTargets> frames(targets.shape(0));
  const auto t = targets.unchecked<3>();
  const auto c = constrained.unchecked<2>();
  for (py::ssize_t n = 0; n < targets.shape(0); ++n) {
    for (int f = 0; f < kFingerCount; ++f) {
      frames[n].pad_constrained[f] = c(n, f) == 1;
      frames[n].state[f] = c(n, f) == 1 ? FingerState::kSound : FingerState::kIdle;
      frames[n].target[f] = glm::dvec3(t(n, f, 0), t(n, f, 1), t(n, f, 2));
    }
  }
  return frames;
}

py::dict NamedNetworks(const WristNetworks& networks) {
  py::dict named;
  for (const auto& [name, net] : networks.Named()) named[py::str(name)] = py::cast(*net);
  return named;
}

WristNetworks FromNetworks(const py::dict& networks, const std::string& kind) {
  std::vector<std::pair<std::string, Mlp>> named;
  for (const auto& [name, net] : networks) {
    named.emplace_back(py::cast<std::string>(name), py::cast<Mlp>(net));
  }
  return WristNetworks::FromNamed(named, WristNetworkKindFromName(kind));
}

DoubleArray Predict(const WristNetworks& networks, const DoubleArg& targets,
                    const BoolArg& constrained) {
  const std::vector<FrameTargets> frames =
      ToFrames(Doubles(targets, "targets"), Flags(constrained, "constrained"));
  DoubleArray out(
      {static_cast<py::ssize_t>(frames.size()), static_cast<py::ssize_t>(kWristParameterCount)});
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    WristNetworkWorkspace workspace = networks.MakeWorkspace();
    for (size_t n = 0; n < frames.size(); ++n) {
      WristParameters p = WristParameters::Constant(std::numeric_limits<double>::quiet_NaN());
      networks.Predict(frames[n], workspace, &p);
      std::copy(p.data(), p.data() + kWristParameterCount, o + n * kWristParameterCount);
    }
  }
  return out;
}

// Calls a Python progress callback from C++ code that runs without the GIL.
std::function<void(int, int)> WithGil(const std::function<void(int, int)>& progress) {
  if (!progress) return {};
  return [progress](int done, int total) {
    py::gil_scoped_acquire acquire;
    progress(done, total);
  };
}

// Frames of targets as arrays: targets (N, 4, 3), constrained (N, 4), string (N, 4),
// state (N, 4), hand_position_x_m (N,), open_string_sounding (N, 4).
py::dict FrameArrays(const std::vector<FrameTargets>& frames) {
  const py::ssize_t n = static_cast<py::ssize_t>(frames.size());
  const py::ssize_t four = kFingerCount;
  DoubleArray targets({n, four, py::ssize_t{3}});
  BoolArray constrained({n, four}), open({n, static_cast<py::ssize_t>(kStringCount)});
  IntArray strings({n, four});
  IntArray states({n, four});
  DoubleArray hand_x({n});
  auto t = targets.mutable_unchecked<3>();
  auto c = constrained.mutable_unchecked<2>();
  auto o = open.mutable_unchecked<2>();
  auto s = strings.mutable_unchecked<2>();
  auto st = states.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const FrameTargets& frame = frames[k];
    for (int f = 0; f < kFingerCount; ++f) {
      for (int i = 0; i < 3; ++i) t(k, f, i) = frame.target[f][i];
      c(k, f) = frame.pad_constrained[f];
      s(k, f) = frame.string[f];
      st(k, f) = static_cast<int>(frame.state[f]);
    }
    for (int string = 0; string < kStringCount; ++string) {
      o(k, string) = frame.open_string_sounding[string];
    }
    hand_x.mutable_at(k) = frame.hand_position_x_m;
  }
  py::dict d;
  d["targets"] = targets;
  d["constrained"] = constrained;
  d["string"] = strings;
  d["state"] = states;
  d["hand_position_x_m"] = hand_x;
  d["open_string_sounding"] = open;
  return d;
}

// The inverse of FrameArrays; open_string_sounding may be left out (no string sounds open).
std::vector<FrameTargets> FramesFromArrays(const py::dict& arrays, const char* name) {
  const DoubleArray targets =
      DictDoubles(arrays, name, "targets", {-1, kFingerCount, 3}, "(N, 4, 3)");
  const py::ssize_t n = targets.shape(0);
  const IntArray constrained = DictFlags(arrays, name, "constrained", {n, kFingerCount}, "(N, 4)");
  std::vector<FrameTargets> frames = ToFrames(targets, constrained);
  const IntArray strings = DictInts(arrays, name, "string", {n, kFingerCount}, "(N, 4)");
  const IntArray states = DictInts(arrays, name, "state", {n, kFingerCount}, "(N, 4)");
  const DoubleArray hand_x = DictDoubles(arrays, name, "hand_position_x_m", {n}, "(N,)");
  for (py::ssize_t k = 0; k < n; ++k) {
    FrameTargets& frame = frames[k];
    for (int f = 0; f < kFingerCount; ++f) {
      const int state = states.at(k, f);
      if (state < 0 || state >= kFingerStateCount) {
        throw std::invalid_argument("state must be 0..5, got " + std::to_string(state));
      }
      frame.state[f] = static_cast<FingerState>(state);
      frame.string[f] = strings.at(k, f);
    }
    frame.hand_position_x_m = hand_x.at(k);
  }
  if (arrays.contains("open_string_sounding")) {
    const IntArray open =
        DictFlags(arrays, name, "open_string_sounding", {n, kStringCount}, "(N, 4)");
    for (py::ssize_t k = 0; k < n; ++k) {
      for (int string = 0; string < kStringCount; ++string) {
        frames[k].open_string_sounding[string] = open.at(k, string) == 1;
      }
    }
  }
  return frames;
}

// The examples as arrays, shared by every accessor: their frames' (FrameArrays), wrist
// (N, 6) and g (N,).
py::dict ExampleArrays(const WristExampleSet& set) {
  std::vector<FrameTargets> frames;
  const py::ssize_t n = static_cast<py::ssize_t>(set.examples.size());
  DoubleArray wrist({n, static_cast<py::ssize_t>(kWristParameterCount)});
  DoubleArray g({n});
  auto w = wrist.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const WristExample& e = set.examples[k];
    frames.push_back(e.targets);
    for (int i = 0; i < kWristParameterCount; ++i) w(k, i) = e.wrist[i];
    g.mutable_at(k) = e.g;
  }
  py::dict d = FrameArrays(frames);
  d["wrist"] = wrist;
  d["g"] = g;
  return d;
}

// The inverse of ExampleArrays (the counts of sampled and infeasible frames are not kept).
WristExampleSet ExamplesFromArrays(const py::dict& arrays) {
  const std::vector<FrameTargets> frames = FramesFromArrays(arrays, "arrays");
  const py::ssize_t n = static_cast<py::ssize_t>(frames.size());
  const DoubleArray wrist =
      DictDoubles(arrays, "arrays", "wrist", {n, kWristParameterCount}, "(N, 6)");
  const DoubleArray g = DictDoubles(arrays, "arrays", "g", {n}, "(N,)");
  WristExampleSet set;
  set.examples.resize(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    WristExample& e = set.examples[k];
    e.targets = frames[k];
    for (int i = 0; i < kWristParameterCount; ++i) e.wrist[i] = wrist.at(k, i);
    e.g = g.at(k);
  }
  set.sampled = static_cast<int>(n);
  return set;
}

py::dict SummaryArrays(const WristTrainSummary& summary) {
  py::list names, curves, validation_curves, statuses;
  for (size_t k = 0; k < summary.names.size(); ++k) {
    names.append(summary.names[k]);
    const TrainSummary& s = summary.summaries[k];
    DoubleArray curve({static_cast<py::ssize_t>(s.cost_per_epoch.size())});
    std::copy(s.cost_per_epoch.begin(), s.cost_per_epoch.end(), curve.mutable_data());
    curves.append(curve);
    DoubleArray validation({static_cast<py::ssize_t>(s.validation_cost_per_epoch.size())});
    std::copy(s.validation_cost_per_epoch.begin(), s.validation_cost_per_epoch.end(),
              validation.mutable_data());
    validation_curves.append(validation);
    statuses.append(TrainStatusName(s.status));
  }
  py::dict d;
  d["names"] = names;
  d["training_examples"] = summary.training_examples;
  d["validation_examples"] = summary.validation_examples;
  d["cost_per_epoch"] = curves;
  d["validation_cost_per_epoch"] = validation_curves;
  d["status"] = statuses;
  std::vector<int> epochs, best;
  std::vector<double> initial_cost, final_cost, final_validation;
  for (const TrainSummary& s : summary.summaries) {
    epochs.push_back(s.epochs);
    best.push_back(s.best_epoch);
    initial_cost.push_back(s.initial_cost);
    final_cost.push_back(s.final_cost);
    final_validation.push_back(s.final_validation_cost);
  }
  d["epochs"] = epochs;
  d["best_epoch"] = best;
  d["initial_cost"] = initial_cost;
  d["final_cost"] = final_cost;
  d["final_validation_cost"] = final_validation;
  return d;
}

std::vector<FingeredNote> ToNotes(const py::dict& notes) {
  const auto column = [&](const char* key) { return Item(notes, "notes", key); };
  const DoubleArray onset = DictDoubles(notes, "notes", "onset_s", {-1}, "(M,)");
  const py::ssize_t m = onset.size();
  const auto duration = DoubleColumn(DoubleArg{column("duration_s")}, "duration_s", m);
  const auto pitch = IntColumn(IntArg{column("pitch")}, "pitch", m);
  const auto string = IntColumn(IntArg{column("string")}, "string", m);
  const auto finger = IntColumn(IntArg{column("finger")}, "finger", m);
  const auto position = IntColumn(IntArg{column("position")}, "position", m);
  const auto frame = IntColumn(IntArg{column("hand_frame")}, "hand_frame", m);
  std::vector<FingeredNote> out(m);
  for (py::ssize_t j = 0; j < m; ++j) {
    FingeredNote& n = out[j];
    n.onset_s = onset.at(j);
    n.duration_s = duration[j];
    n.pitch_midi = pitch[j];
    n.string = string[j];
    n.finger = finger[j];
    n.position = position[j];
    n.hand_frame = frame[j];
  }
  return out;
}

std::vector<HandPose> ToPoses(const DoubleArray& wrist_position,
                              const DoubleArray& wrist_orientation,
                              const DoubleArray& finger_angles, const DoubleArray& thumb_angles) {
  RequireShape(wrist_position, "wrist_position", {-1, 3}, "(N, 3)");
  const py::ssize_t n = wrist_position.shape(0);
  RequireShape(wrist_orientation, "wrist_orientation", {n, 4}, "(N, 4)");
  RequireShape(finger_angles, "finger_angles", {n, kFingerCount, kAnglesPerDigit}, "(N, 4, 4)");
  RequireShape(thumb_angles, "thumb_angles", {n, kAnglesPerDigit}, "(N, 4)");
  RequireFinite(wrist_position, "wrist_position");
  RequireFinite(wrist_orientation, "wrist_orientation");
  RequireFinite(finger_angles, "finger_angles");
  RequireFinite(thumb_angles, "thumb_angles");
  std::vector<HandPose> poses(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    HandPose& pose = poses[i];
    pose.wrist.position =
        glm::dvec3(wrist_position.at(i, 0), wrist_position.at(i, 1), wrist_position.at(i, 2));
    pose.wrist.orientation =
        glm::normalize(glm::dquat(wrist_orientation.at(i, 0), wrist_orientation.at(i, 1),
                                  wrist_orientation.at(i, 2), wrist_orientation.at(i, 3)));
    for (int f = 0; f < kFingerCount; ++f) {
      for (int k = 0; k < kAnglesPerDigit; ++k) pose.angles[f][k] = finger_angles.at(i, f, k);
    }
    for (int k = 0; k < kAnglesPerDigit; ++k) pose.angles[kThumb][k] = thumb_angles.at(i, k);
  }
  return poses;
}

py::dict ComparisonArrays(const std::vector<NetworkWristComparison>& rows) {
  const py::ssize_t n = static_cast<py::ssize_t>(rows.size());
  const py::ssize_t six = kWristParameterCount, terms = kGTermCount;
  IntArray frame({n}), member({n});
  DoubleArray optimised({n, six}), training({n, six}), relabelled({n, six}), predicted({n, six}),
      relabelled_whole_frame({n, six});
  BoolArray training_feasible({n}), whole_frame_feasible({n}), reaches({n}), feasible({n}),
      reaches_after_steps({n});
  DoubleArray g_optimised({n}), g_predicted({n}), terms_optimised({n, terms}),
      terms_predicted({n, terms});
  for (py::ssize_t k = 0; k < n; ++k) {
    const NetworkWristComparison& c = rows[k];
    frame.mutable_at(k) = c.frame;
    member.mutable_at(k) = c.member;
    for (int i = 0; i < kWristParameterCount; ++i) {
      optimised.mutable_at(k, i) = c.optimised[i];
      training.mutable_at(k, i) = c.training[i];
      relabelled.mutable_at(k, i) = c.relabelled[i];
      relabelled_whole_frame.mutable_at(k, i) = c.relabelled_whole_frame[i];
      predicted.mutable_at(k, i) = c.predicted[i];
    }
    training_feasible.mutable_at(k) = c.training_feasible;
    whole_frame_feasible.mutable_at(k) = c.whole_frame_feasible;
    reaches.mutable_at(k) = c.reaches;
    reaches_after_steps.mutable_at(k) = c.reaches_after_steps;
    feasible.mutable_at(k) = c.feasible;
    g_optimised.mutable_at(k) = c.g_optimised;
    g_predicted.mutable_at(k) = c.g_predicted;
    for (int i = 0; i < kGTermCount; ++i) {
      terms_optimised.mutable_at(k, i) = c.terms_optimised[i];
      terms_predicted.mutable_at(k, i) = c.terms_predicted[i];
    }
  }
  py::dict d;
  d["frame"] = frame;
  d["member"] = member;
  d["optimised"] = optimised;
  d["training"] = training;
  d["relabelled"] = relabelled;
  d["predicted"] = predicted;
  d["training_feasible"] = training_feasible;
  d["relabelled_whole_frame"] = relabelled_whole_frame;
  d["whole_frame_feasible"] = whole_frame_feasible;
  d["reaches"] = reaches;
  d["reaches_after_steps"] = reaches_after_steps;
  d["feasible"] = feasible;
  d["g_optimised"] = g_optimised;
  d["g_predicted"] = g_predicted;
  d["terms_optimised"] = terms_optimised;
  d["terms_predicted"] = terms_predicted;
  return d;
}

}  // namespace

void BindWristNetworks(py::module_& m) {
  m.def(
      "wrist_network_member",
      [](const BoolArg& flags) {
        const IntArray constrained = Flags(flags, "constrained");
        RequireShape(constrained, "constrained", {kFingerCount}, "(4,)");
        std::array<bool, kFingerCount> c{};
        for (int f = 0; f < kFingerCount; ++f) c[f] = constrained.at(f) == 1;
        return WristNetworkMember(c);
      },
      py::arg("constrained"),
      "Member of the paper's set that the constrained fingers (4,) bool pick: 0..3 the "
      "1-finger networks NN_1..NN_4, 4..9 the pairs NN_12, NN_13, NN_14, NN_23, NN_24, "
      "NN_34 of the lowest and highest constrained finger; -1 for none.");
  m.def("wrist_network_member_name", &WristNetworkMemberName, py::arg("member"),
        "The member's name in network files: '1'..'4', '12'..'34'.");

  py::class_<WristNetworks>(
      m, "WristNetworks",
      "Networks from the constrained fingers' pad targets to the six wrist parameters "
      "(position in the violin frame, metres; rotation vector in radians about the wrist "
      "module's reference playing orientation): the paper's set (kind 'paper_set') or one "
      "single network (kind 'single').")
      .def_static("paper_set", &WristNetworks::PaperSet, py::arg("seed") = 0,
                  "The paper's set with random initial weights: per member a position "
                  "network (3-3 or 6-3) and an orientation network (3-6-3 or 6-6-3), binary "
                  "sigmoid.")
      .def_static(
          "single",
          [](const std::vector<int>& hidden, const std::string& activation, std::uint64_t seed) {
            return WristNetworks::Single(hidden, ActivationFromName(activation), seed);
          },
          py::arg("hidden") = std::vector<int>{64, 64}, py::arg("activation") = "tanh",
          py::arg("seed") = 0,
          "One network 16 -> hidden -> 6 (four pad targets and four active flags in), "
          "`activation` on the hidden layers, linear output.")
      .def_static("from_networks", &FromNetworks, py::arg("networks"),
                  py::arg("kind") = "paper_set",
                  "From named networks (a dict name -> Mlp, as load_networks returns): "
                  "position_<member> and orientation_<member> for the set, 'single' for the "
                  "single network; other names are ignored.")
      .def("networks", &NamedNetworks,
           "Copies of the networks by file name (for save_networks), in a fixed order.")
      .def_property_readonly("kind",
                             [](const WristNetworks& n) { return WristNetworkKindName(n.kind()); })
      .def_property_readonly("parameter_count", &WristNetworks::parameter_count,
                             "Weights and biases in all.")
      .def_property("trained_hand_length_m", &WristNetworks::trained_hand_length_m,
                    &WristNetworks::set_trained_hand_length_m,
                    "Hand.length_m of the hand whose examples the networks learned (the adult "
                    "hand's unless set; network files record it).")
      .def("predict", &Predict, py::arg("targets"), py::arg("constrained"),
           "Wrist parameters (N, 6) for pad targets (N, 4, 3) (violin frame, metres) with "
           "constrained flags (N, 4); NaN rows where no finger is constrained.");

  py::class_<NetworkWristOptions>(m, "NetworkWristOptions",
                                  "NN mode's settings: the drift to the rest pose with no "
                                  "constrained finger, and the repair of a wrist that misses a stop.")
      .def(py::init<>())
      .def_readwrite("rest_time_constant_s", &NetworkWristOptions::rest_time_constant_s)
      .def_property(
          "reach_iterations", [](const NetworkWristOptions& o) { return o.repair.reach_iterations; },
          [](NetworkWristOptions& o, int v) { o.repair.reach_iterations = v; },
          "Gauss-Newton steps moving the networks' wrist onto the stops (0: none).")
      .def_property(
          "reach_tolerance_m",
          [](const NetworkWristOptions& o) { return o.repair.reach_tolerance_m; },
          [](NetworkWristOptions& o, double v) { o.repair.reach_tolerance_m = v; },
          "Pad-to-target distance (m) at which the reach steps stop.")
      .def_property(
          "polish_infeasible",
          [](const NetworkWristOptions& o) { return o.repair.polish_infeasible; },
          [](NetworkWristOptions& o, bool v) { o.repair.polish_infeasible = v; },
          "Polish a frame still infeasible by Powell over G.")
      .def_property(
          "rescue_polished",
          [](const NetworkWristOptions& o) { return o.repair.rescue_polished; },
          [](NetworkWristOptions& o, bool v) { o.repair.rescue_polished = v; },
          "After a failed polish, also run the optimisation mode's rescue search.")
      .def_property(
          "polish_ftol", [](const NetworkWristOptions& o) { return o.repair.polish_ftol; },
          [](NetworkWristOptions& o, double v) { o.repair.polish_ftol = v; },
          "Powell's relative tolerance on G for the polish.")
      .def_property(
          "polish_xtol", [](const NetworkWristOptions& o) { return o.repair.polish_xtol; },
          [](NetworkWristOptions& o, double v) { o.repair.polish_xtol = v; },
          "Powell's tolerance on the scaled wrist for the polish.")
      .def_readwrite("hold_or_solve_infeasible", &NetworkWristOptions::hold_or_solve_infeasible,
                     "A frame still infeasible after the repair: try the wrist of the frame "
                     "before moved onto the stops, then the optimisation mode's solve.")
      .def("validate", &NetworkWristOptions::Validate,
           "Raise ValueError naming the first bad setting.");

  py::class_<WristExampleOptions>(
      m, "WristExampleOptions",
      "The sampling of fingertip configurations and the training-mode solve (see "
      "wrist_networks.hpp for each default's source).")
      .def(py::init<>())
      .def_readwrite("samples", &WristExampleOptions::samples)
      .def_readwrite("seed", &WristExampleOptions::seed)
      .def_readwrite("lowest_frame", &WristExampleOptions::lowest_frame)
      .def_readwrite("highest_frame", &WristExampleOptions::highest_frame)
      .def_readwrite("pair_share", &WristExampleOptions::pair_share)
      .def_readwrite("in_between_share", &WristExampleOptions::in_between_share)
      .def_readwrite("fifth_share", &WristExampleOptions::fifth_share)
      .def_readwrite("lifted_share", &WristExampleOptions::lifted_share)
      .def_readwrite("lift_max_m", &WristExampleOptions::lift_max_m)
      .def_readwrite("starts", &WristExampleOptions::starts)
      .def_readwrite("start_position_m", &WristExampleOptions::start_position_m)
      .def_readwrite("start_rotation_rad", &WristExampleOptions::start_rotation_rad)
      .def_readwrite("threads", &WristExampleOptions::threads)
      .def_readwrite("wrist", &WristExampleOptions::wrist,
                     "The training-mode G's WristOptions (training_wrist_options of the "
                     "defaults).")
      .def_static("training_wrist_options", &WristExampleOptions::TrainingWristOptions,
                  py::arg("base"),
                  "`base` without the wrist-shift term and with the rest term at weight 1.")
      .def("validate", &WristExampleOptions::Validate,
           "Raise ValueError naming the first bad setting.");

  py::class_<WristExampleSet>(m, "WristExampleSet",
                              "Training examples: the feasible sampled frames and their "
                              "training-mode wrists.")
      .def_static("from_arrays", &ExamplesFromArrays, py::arg("arrays"),
                  "Examples from the dict that `arrays` gives (e.g. saved with numpy).")
      .def_property_readonly("arrays", &ExampleArrays,
                             "Dict of arrays over the N examples: targets (N, 4, 3) metres, "
                             "constrained (N, 4) bool, string (N, 4) (-1 none), state (N, 4) "
                             "finger states, hand_position_x_m (N,), wrist (N, 6) "
                             "parameters, g (N,).")
      .def("__len__", [](const WristExampleSet& s) { return s.examples.size(); })
      .def_readonly("sampled", &WristExampleSet::sampled)
      .def_readonly("infeasible", &WristExampleSet::infeasible)
      .def_readonly("evaluations", &WristExampleSet::evaluations);

  m.def(
      "generate_wrist_examples",
      [](const HandModel& hand, const ViolinModel& violin, const WristExampleOptions& options,
         const std::function<void(int, int)>& progress) {
        const auto callback = WithGil(progress);
        py::gil_scoped_release release;
        return GenerateWristExamples(hand, violin, options, callback);
      },
      py::arg("hand"), py::arg("violin"), py::arg("options"), py::arg("progress") = nullptr,
      "Sample options.samples fingertip configurations and solve each in training mode; "
      "progress(done, total) is called now and then. Deterministic given options.seed.");

  m.def(
      "relabel_wrist_examples",
      [](const WristExampleSet& examples, const WristNetworks& labeller, const HandModel& hand,
         const ViolinModel& violin, const WristExampleOptions& options,
         const std::function<void(int, int)>& progress) {
        WristExampleSet relabelled = examples;
        const auto callback = WithGil(progress);
        int changed = 0;
        {
          py::gil_scoped_release release;
          changed = RelabelWristExamples(hand, violin, options, labeller, relabelled.examples,
                                         &relabelled.evaluations, callback);
        }
        return py::make_tuple(relabelled, changed);
      },
      py::arg("examples"), py::arg("labeller"), py::arg("hand"), py::arg("violin"),
      py::arg("options"), py::arg("progress") = nullptr,
      "The examples relabelled (continuation): each solved in training mode again from the "
      "labeller's prediction, one start, and replaced where that is feasible and of lower G. "
      "Returns (the new WristExampleSet, how many were replaced); evaluations adds theirs.");

  m.def(
      "train_wrist_networks",
      [](WristNetworks& networks, const WristExampleSet& examples, int epochs,
         double validation_share, int validation_patience, int threads, std::uint64_t seed,
         const std::string& recipe, const std::optional<double>& learning_rate_decay,
         const std::function<void(int, int)>& progress) {
        WristTrainOptions options =
            recipe == "adam" ? WristTrainOptions::SingleNetworkTrainOptions() : WristTrainOptions();
        if (recipe != "adam" && recipe != "paper") {
          throw std::invalid_argument("recipe must be 'paper' or 'adam', got '" + recipe + "'");
        }
        options.train.max_epochs = epochs;
        if (learning_rate_decay) options.train.learning_rate_decay = *learning_rate_decay;
        options.train.seed = seed;
        options.train.validation_patience = validation_patience;
        options.validation_share = validation_share;
        options.threads = threads;
        const auto callback = WithGil(progress);
        WristTrainSummary summary;
        {
          py::gil_scoped_release release;
          summary = TrainWristNetworks(networks, examples.examples, options, callback);
        }
        return SummaryArrays(summary);
      },
      py::arg("networks"), py::arg("examples"), py::kw_only(), py::arg("epochs"),
      py::arg("validation_share") = WristTrainOptions().validation_share,
      py::arg("validation_patience") = 0, py::arg("threads") = 1, py::arg("seed") = 0,
      py::arg("recipe") = "paper", py::arg("learning_rate_decay") = py::none(),
      py::arg("progress") = nullptr,
      "Train each network on its share of the examples: recipe 'paper' (online SGD, "
      "learning rate 0.04) or 'adam' (Adam, WristTrainOptions::SingleNetworkTrainOptions), "
      "the recipe's step-size decay per epoch unless learning_rate_decay is given. Returns a "
      "dict per network (names, examples, cost curves, status).");

  m.def(
      "constrained_frame_targets",
      [](const py::dict& notes, int frame_count, double fps, const HandModel& hand,
         const ViolinModel& violin) {
        const std::vector<FingeredNote> fingered = ToNotes(notes);
        ConstrainedFrames frames;
        {
          py::gil_scoped_release release;
          frames = FramesWithConstrainedFinger(hand, violin, fingered, frame_count, fps,
                                               TimelineOptions());
        }
        py::dict d = FrameArrays(frames.targets);
        d["frame"] = py::array_t<int>(static_cast<py::ssize_t>(frames.frames.size()),
                                      frames.frames.data());
        return d;
      },
      py::arg("notes"), py::arg("frame_count"), py::arg("fps"), py::arg("hand"),
      py::arg("violin"),
      "The frames with a constrained finger of a performance (its notes dict, frame_count "
      "frames at fps), the frames compare_network_wrists compares: a dict of M frames' "
      "targets as WristExampleSet.arrays has them (targets (M, 4, 3) m, constrained, string, "
      "state, hand_position_x_m (M,) the timeline's, open_string_sounding (M, 4)) and frame "
      "(M,), their indices.");

  m.def(
      "example_frames",
      [](const py::dict& frames, const ViolinModel& violin) {
        std::vector<FrameTargets> examples = FramesFromArrays(frames, "frames");
        for (FrameTargets& t : examples) t = ExampleTargets(violin, t);
        return FrameArrays(examples);
      },
      py::arg("frames"), py::arg("violin"),
      "Each of M frames (a dict as constrained_frame_targets gives) as a training example "
      "holds it, the dict solve_training_frames solves: the constrained fingers alone (no "
      "finger in flight, no open string sounding) and the hand position they imply. "
      "ValueError for a frame without a constrained finger.");

  m.def(
      "solve_training_frames",
      [](const py::dict& frames, const IntArg& seed_indices, const HandModel& hand,
         const ViolinModel& violin, const WristExampleOptions& options,
         const std::vector<WristNetworks>& labellers,
         const std::function<void(int, int)>& progress) {
        const std::vector<FrameTargets> targets = FramesFromArrays(frames, "frames");
        const IntArray seeds = Ints(seed_indices, "seed_indices");
        RequireShape(seeds, "seed_indices", {static_cast<py::ssize_t>(targets.size())}, "(M,)");
        std::vector<std::uint64_t> indices;
        for (py::ssize_t k = 0; k < seeds.size(); ++k) {
          if (seeds.at(k) < 0) throw std::invalid_argument("seed_indices must be >= 0");
          indices.push_back(static_cast<std::uint64_t>(seeds.at(k)));
        }
        const auto callback = WithGil(progress);
        std::vector<TrainingFrameSolve> solves;
        {
          py::gil_scoped_release release;
          solves = SolveTrainingFrames(hand, violin, options, targets, indices,
                                       labellers, callback);
        }
        const py::ssize_t n = static_cast<py::ssize_t>(solves.size());
        DoubleArray wrist({n, static_cast<py::ssize_t>(kWristParameterCount)}), g({n});
        DoubleArray hand_x({n});
        BoolArray feasible({n});
        IntArray evaluations({n});
        for (py::ssize_t k = 0; k < n; ++k) {
          hand_x.mutable_at(k) = ImpliedHandPosition(violin, targets[k]);
          for (int i = 0; i < kWristParameterCount; ++i) {
            wrist.mutable_at(k, i) = solves[k].wrist[i];
          }
          g.mutable_at(k) = solves[k].g;
          feasible.mutable_at(k) = solves[k].feasible;
          evaluations.mutable_at(k) = solves[k].evaluations;
        }
        py::dict d;
        d["wrist"] = wrist;
        d["g"] = g;
        d["feasible"] = feasible;
        d["evaluations"] = evaluations;
        d["hand_position_x_m"] = hand_x;
        return d;
      },
      py::arg("frames"), py::arg("seed_indices"), py::arg("hand"), py::arg("violin"),
      py::arg("options"), py::arg("labellers") = std::vector<WristNetworks>(),
      py::arg("progress") = nullptr,
      "The training-mode solve of M frames (a dict as constrained_frame_targets gives; each "
      "frame taken as its example: its constrained fingers alone and the hand position they "
      "imply), frame k's starts drawn "
      "from (options.seed, seed_indices[k]), each feasible one then relabelled from the "
      "prediction of each of `labellers` in turn: dict of wrist (M, 6) parameters, g (M,), "
      "feasible (M,) bool, evaluations (M,), hand_position_x_m (M,) the implied one. On "
      "options.threads threads, the same result.");

  m.def(
      "compare_network_wrists",
      [](const WristNetworks& networks, const py::dict& notes, const DoubleArg& wrist_position,
         const DoubleArg& wrist_orientation, const DoubleArg& finger_angles,
         const DoubleArg& thumb_angles, double fps, const HandModel& hand,
         const ViolinModel& violin, const WristExampleOptions& training,
         const std::vector<WristNetworks>& labellers,
         const std::function<void(int, int)>& progress) {
        const std::vector<FingeredNote> fingered = ToNotes(notes);
        const std::vector<HandPose> poses =
            ToPoses(Doubles(wrist_position, "wrist_position"),
                    Doubles(wrist_orientation, "wrist_orientation"),
                    Doubles(finger_angles, "finger_angles"), Doubles(thumb_angles, "thumb_angles"));
        const auto callback = WithGil(progress);
        std::vector<NetworkWristComparison> rows;
        {
          py::gil_scoped_release release;
          rows = CompareNetworkWrists(hand, violin, fingered, poses, fps, TimelineOptions(),
                                      WristOptions(), networks, training,
                                      labellers, callback);
        }
        return ComparisonArrays(rows);
      },
      py::arg("networks"), py::arg("notes"), py::arg("wrist_position"),
      py::arg("wrist_orientation"), py::arg("finger_angles"), py::arg("thumb_angles"),
      py::arg("fps"), py::arg("hand"), py::arg("violin"), py::arg("training"),
      py::arg("labellers") = std::vector<WristNetworks>(), py::arg("progress") = nullptr,
      "The networks against the optimiser on every frame with a constrained finger of an "
      "optimisation-mode performance (its notes dict and per-frame poses at fps): per frame "
      "(M rows) frame, member, the wrist parameters (M, 6) optimised, training (the "
      "training-mode optimiser on the frame's example: its constrained fingers alone, as "
      "the examples are made), relabelled (that relabelled from each of `labellers` in turn; "
      "training without them) and predicted, training_feasible, relabelled_whole_frame and "
      "whole_frame_feasible (the same on the frame's whole targets, fingers in flight and "
      "open strings included), "
      "reaches (IK puts every stop within 0.5 mm at the networks' wrist), feasible, "
      "reaches_after_steps (the same after NN mode's reach steps), and "
      "the optimisation mode's G (and its terms) at the optimised and the predicted wrist.");
}

}  // namespace violinhand::bindings

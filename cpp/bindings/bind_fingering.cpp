#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "bindings.hpp"
#include "violinhand/fingering.hpp"

namespace violinhand::bindings {

namespace {

// A 1-D array of whole numbers (given as any numeric dtype), checked for shape and value.
std::vector<int> WholeNumbers(const DoubleArg& arg, const char* name, py::ssize_t size) {
  const IntArray array = Ints(IntArg{arg.value}, name);
  RequireShape(array, name, {size}, "(N,) like pitch");
  return std::vector<int>(array.data(), array.data() + array.size());
}

std::vector<double> Values(const DoubleArray& array, const char* name, py::ssize_t size) {
  RequireShape(array, name, {size}, "(N,) like pitch");
  RequireFinite(array, name);
  return std::vector<double>(array.data(), array.data() + array.size());
}

IntArray ToIntArray(const std::vector<int>& v) {
  IntArray out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

DoubleArray ToDoubleArray(const std::vector<double>& v) {
  DoubleArray out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

template <size_t N>
DoubleArray ToDoubleArray(const std::array<double, N>& v) {
  return ToDoubleArray(std::vector<double>(v.begin(), v.end()));
}

FingeringGraph MakeGraph(const DoubleArg& pitch, const DoubleArg& onset_s,
                         const DoubleArg& duration_s, const DoubleArg& velocity,
                         const DoubleArg& chord, const DoubleArg& string, const DoubleArg& finger,
                         const std::optional<HandModel>& hand,
                         const std::optional<FingeringOptions>& options,
                         const std::optional<HandSpanOptions>& span_options,
                         const std::optional<ViolinModel>& violin,
                         const std::vector<std::tuple<int, int, int, int>>& forbidden) {
  const IntArray pitches = Ints(IntArg{pitch.value}, "pitch");
  RequireShape(pitches, "pitch", {-1}, "(N,)");
  const py::ssize_t n = pitches.size();
  const std::vector<int> p(pitches.data(), pitches.data() + n);
  const std::vector<double> on = Values(Doubles(onset_s, "onset_s"), "onset_s", n);
  const std::vector<double> dur = Values(Doubles(duration_s, "duration_s"), "duration_s", n);
  const std::vector<double> vel = Values(Doubles(velocity, "velocity"), "velocity", n);
  const std::vector<int> ch = WholeNumbers(chord, "chord", n);
  const std::vector<int> st = WholeNumbers(string, "string", n);
  const std::vector<int> fi = WholeNumbers(finger, "finger", n);
  std::vector<FingeringNote> notes(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    notes[i] = {p[i], on[i], dur[i], vel[i], ch[i], st[i], fi[i]};
  }
  std::vector<ForbiddenPlacement> forbid;
  for (const auto& [note, s, f, position] : forbidden) forbid.push_back({note, {s, f, position}});
  const FingeringModel model = FingeringModel::From(
      hand.value_or(HandModel::Adult()), violin.value_or(ViolinModel()),
      options.value_or(FingeringOptions()), span_options.value_or(HandSpanOptions()));
  return FingeringGraph(model, notes, forbid);
}

py::dict SummaryDict(const FingeringSummary& s) {
  py::dict d;
  d["status"] = s.status == FingeringStatus::kOptimal ? "optimal" : "infeasible";
  d["initial_cost"] = s.initial_cost;
  d["total_cost"] = s.total_cost;
  d["candidates"] = s.candidates;
  d["nodes_expanded"] = s.nodes_expanded;
  d["nodes_generated"] = s.nodes_generated;
  d["duplicates_pruned"] = s.duplicates_pruned;
  d["peak_queue"] = s.peak_queue;
  return d;
}

}  // namespace

void BindFingering(py::module_& m) {
  py::class_<FingeringOptions> options(
      m, "FingeringOptions",
      "Weights of the fingering effort (dimensionless; 1 = a finger at the edge of its "
      "comfortable reach). See cpp/include/violinhand/fingering.hpp for each term.");
  options.def(py::init<>()).def("validate", &FingeringOptions::Validate);
#define VIOLINHAND_FIELD(name) options.def_readwrite(#name, &FingeringOptions::name)
  VIOLINHAND_FIELD(stretch_weight);
  VIOLINHAND_FIELD(contraction_weight);
  VIOLINHAND_FIELD(position_weight_per_cm);
  VIOLINHAND_FIELD(beyond_heel_weight_per_cm);
  VIOLINHAND_FIELD(outside_first_position_weight);
  VIOLINHAND_FIELD(open_sustain_weight);
  VIOLINHAND_FIELD(open_sustain_s);
  VIOLINHAND_FIELD(open_loud_weight);
  VIOLINHAND_FIELD(open_loud_velocity);
  VIOLINHAND_FIELD(shift_weight);
  VIOLINHAND_FIELD(shift_weight_per_cm);
  VIOLINHAND_FIELD(shift_speed_weight);
  VIOLINHAND_FIELD(shift_free_discount);
  VIOLINHAND_FIELD(shift_free_full_s);
  VIOLINHAND_FIELD(shift_hold_share);
  VIOLINHAND_FIELD(crossing_weight);
  VIOLINHAND_FIELD(crossing_skip_weight);
  VIOLINHAND_FIELD(crossing_fast_ioi_s);
  VIOLINHAND_FIELD(same_finger_weight);
  VIOLINHAND_FIELD(same_finger_fifth_weight);
  VIOLINHAND_FIELD(broken_double_stop_weight);
  VIOLINHAND_FIELD(broken_string_pair_change_weight);
#undef VIOLINHAND_FIELD

  py::class_<HandSpanOptions>(m, "HandSpanOptions", "How the hand's span is derived.")
      .def(py::init<>())
      .def_readwrite("playing_mcp_flexion_rad", &HandSpanOptions::playing_mcp_flexion_rad)
      .def_readwrite("playing_pip_flexion_rad", &HandSpanOptions::playing_pip_flexion_rad)
      .def_readwrite("comfortable_share", &HandSpanOptions::comfortable_share);

  py::class_<HandSpan>(m, "HandSpan",
                       "Reach of each finger (index 0 = finger 1) along the string in one hand "
                       "frame, metres from the index's natural place toward the bridge.")
      .def_property_readonly("natural_m",
                             [](const HandSpan& s) { return ToDoubleArray(s.natural_m); })
      .def_property_readonly("comfortable_back_m",
                             [](const HandSpan& s) { return ToDoubleArray(s.comfortable_back_m); })
      .def_property_readonly(
          "comfortable_forward_m",
          [](const HandSpan& s) { return ToDoubleArray(s.comfortable_forward_m); })
      .def_property_readonly("max_back_m",
                             [](const HandSpan& s) { return ToDoubleArray(s.max_back_m); })
      .def_property_readonly("max_forward_m",
                             [](const HandSpan& s) { return ToDoubleArray(s.max_forward_m); })
      .def_readonly("pad_width_m", &HandSpan::pad_width_m);

  m.def(
      "fingering_hand_span",
      [](const HandModel& hand, const std::optional<HandSpanOptions>& options) {
        return FingeringHandSpan(hand, options.value_or(HandSpanOptions()));
      },
      py::arg("hand"), py::arg("options") = py::none(),
      "How far each finger of `hand` reaches along a string in one hand frame.");
  m.def("position_number", &PositionNumber, py::arg("frame_semitones"),
        "Conventional position number of a hand frame (semitones of the index's stop).");

  py::class_<Fingering>(m, "FingeringSolution", "One fingering, score order.")
      .def_property_readonly(
          "string", [](const Fingering& f) { return ToIntArray(f.string); }, "(N,) int: 0 G .. 3 E")
      .def_property_readonly(
          "finger", [](const Fingering& f) { return ToIntArray(f.finger); },
          "(N,) int: 0 open .. 4 little")
      .def_property_readonly(
          "position", [](const Fingering& f) { return ToIntArray(f.position); },
          "(N,) int: conventional position number")
      .def_property_readonly(
          "frame", [](const Fingering& f) { return ToIntArray(f.frame); },
          "(N,) int: semitones of the index's natural stop (hand frame)")
      .def_property_readonly(
          "cost", [](const Fingering& f) { return ToDoubleArray(f.cost); },
          "(N,) float: each note's effort and that of the step into it")
      .def_readonly("total_cost", &Fingering::total_cost);

  py::class_<FingeringGraph>(
      m, "FingeringGraph",
      "Candidates and effort of a score's fingering. Arrays are (N,) in score order: MIDI "
      "pitch, onset and duration in seconds, velocity 0..1, chord id (-1 alone), and the "
      "string and finger printed in the score (-1 free). forbidden: (note, string, finger, "
      "position) tuples, -1 = any.")
      .def(py::init(&MakeGraph), py::arg("pitch"), py::arg("onset_s"), py::arg("duration_s"),
           py::arg("velocity"), py::arg("chord"), py::arg("string"), py::arg("finger"),
           py::arg("hand") = py::none(), py::arg("options") = py::none(),
           py::arg("span_options") = py::none(), py::arg("violin") = py::none(),
           py::arg("forbidden") = std::vector<std::tuple<int, int, int, int>>())
      .def_property_readonly("note_count", &FingeringGraph::note_count)
      .def_property_readonly(
          "order", [](const FingeringGraph& g) { return ToIntArray(g.order()); },
          "(N,) int: score index of each note in serial order")
      .def_property_readonly("feasible", &FingeringGraph::feasible)
      .def_property_readonly("span", [](const FingeringGraph& g) { return g.model().span; })
      .def(
          "candidates",
          [](const FingeringGraph& g, int k) {
            if (k < 0 || k >= g.note_count()) throw std::out_of_range("k must lie in 0..N-1");
            std::vector<int> string, finger, frame, semitones, position;
            std::vector<double> unary;
            for (int c = 0; c < g.candidate_count(k); ++c) {
              const Candidate& cand = g.candidate(k, c);
              string.push_back(cand.string);
              finger.push_back(cand.finger);
              frame.push_back(cand.frame);
              semitones.push_back(cand.semitones);
              position.push_back(cand.position);
              unary.push_back(cand.unary);
            }
            py::dict d;
            d["string"] = ToIntArray(string);
            d["finger"] = ToIntArray(finger);
            d["frame"] = ToIntArray(frame);
            d["semitones"] = ToIntArray(semitones);
            d["position"] = ToIntArray(position);
            d["unary"] = ToDoubleArray(unary);
            return d;
          },
          py::arg("k"), "Candidates of serial note k: dict of (K,) arrays.")
      .def(
          "transition_costs",
          [](const FingeringGraph& g, int k) {
            if (k < 0 || k + 1 >= g.note_count()) throw std::out_of_range("k must lie in 0..N-2");
            DoubleArray out({g.candidate_count(k), g.candidate_count(k + 1)});
            auto o = out.mutable_unchecked<2>();
            for (int a = 0; a < g.candidate_count(k); ++a) {
              for (int b = 0; b < g.candidate_count(k + 1); ++b)
                o(a, b) = g.TransitionCost(k, a, b);
            }
            return out;
          },
          py::arg("k"),
          "(K_k, K_k+1) efforts of stepping from serial note k to k + 1, excluding the "
          "second note's own effort; inf where impossible.")
      .def(
          "solve",
          [](const FingeringGraph& g, const std::string& method) {
            FingeringSummary summary;
            Fingering f;
            {
              py::gil_scoped_release release;
              if (method == "best_first") {
                f = SolveBestFirst(g, &summary);
              } else if (method == "dynamic_programming") {
                f = SolveDynamicProgramming(g, &summary);
              } else {
                throw std::invalid_argument("method must be 'best_first' or " +
                                            std::string("'dynamic_programming', got '") + method +
                                            "'");
              }
            }
            return py::make_tuple(f, SummaryDict(summary));
          },
          py::arg("method") = "best_first",
          "(FingeringSolution, summary dict); the solution is empty when infeasible.")
      .def("k_best", &KBestFingerings, py::arg("k"), py::call_guard<py::gil_scoped_release>(),
           "The k cheapest fingerings differing in some note's (string, finger, position).")
      .def(
          "alternatives",
          [](const FingeringGraph& g) {
            std::vector<std::vector<Alternative>> all;
            {
              py::gil_scoped_release release;
              all = PlacementAlternatives(g);
            }
            py::list out;
            for (const auto& note : all) {
              py::list entries;
              for (const Alternative& a : note) {
                entries.append(py::make_tuple(a.placement.string, a.placement.finger,
                                              a.placement.position, a.frame, a.total_cost));
              }
              out.append(entries);
            }
            return out;
          },
          "Per score note, [(string, finger, position, frame, total_cost)] cheapest first: the "
          "best complete fingering through each placement (exact min-marginals).")
      .def(
          "path_cost",
          [](const FingeringGraph& g, const std::vector<int>& path) {
            return FingeringOfPath(g, path).total_cost;
          },
          py::arg("path"), "Total effort of a path (candidate index per serial note).");
}

}  // namespace violinhand::bindings

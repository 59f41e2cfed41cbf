// Module motion: the synthesis driver (optimisation and NN mode) and its settings.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "violinhand/fingering.hpp"
#include "violinhand/motion.hpp"

namespace violinhand::bindings {

namespace {

template <typename T>
py::array_t<T> Empty(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(shape);
}

py::dict ToDict(const Performance& p) {
  const py::ssize_t n = static_cast<py::ssize_t>(p.time_s.size());
  auto time = Empty<double>({n});
  auto wrist_position = Empty<double>({n, 3});
  auto wrist_orientation = Empty<double>({n, 4});
  auto finger_angles = Empty<double>({n, kFingerCount, kAnglesPerDigit});
  auto thumb_angles = Empty<double>({n, kAnglesPerDigit});
  auto tips = Empty<double>({n, kFingerCount, 3});
  auto thumb_position = Empty<double>({n, 3});
  auto states = Empty<int32_t>({n, kFingerCount});
  auto finger_notes = Empty<int32_t>({n, kFingerCount});
  auto bow_pose = Empty<double>({n, 4, 4});
  auto bow_position = Empty<double>({n});
  auto bow_velocity = Empty<double>({n});
  auto bow_string = Empty<int32_t>({n, 2});
  auto g_terms = Empty<double>({n, kGTermCount});
  auto evaluations = Empty<int32_t>({n});
  auto iterations = Empty<int32_t>({n});
  auto feasible = Empty<bool>({n});
  auto thumb_residual = Empty<double>({n});
  auto wrist_source = Empty<int32_t>({n});
  auto t = time.mutable_unchecked<1>();
  auto wp = wrist_position.mutable_unchecked<2>();
  auto wo = wrist_orientation.mutable_unchecked<2>();
  auto fa = finger_angles.mutable_unchecked<3>();
  auto ta = thumb_angles.mutable_unchecked<2>();
  auto tp = tips.mutable_unchecked<3>();
  auto th = thumb_position.mutable_unchecked<2>();
  auto st = states.mutable_unchecked<2>();
  auto fn = finger_notes.mutable_unchecked<2>();
  auto bp = bow_pose.mutable_unchecked<3>();
  auto bx = bow_position.mutable_unchecked<1>();
  auto bv = bow_velocity.mutable_unchecked<1>();
  auto bs = bow_string.mutable_unchecked<2>();
  auto g = g_terms.mutable_unchecked<2>();
  auto ev = evaluations.mutable_unchecked<1>();
  auto it = iterations.mutable_unchecked<1>();
  auto fe = feasible.mutable_unchecked<1>();
  auto tr = thumb_residual.mutable_unchecked<1>();
  auto ws = wrist_source.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const HandPose& pose = p.poses[i];
    t(i) = p.time_s[i];
    const glm::dquat& q = pose.wrist.orientation;
    for (int c = 0; c < 3; ++c) {
      wp(i, c) = pose.wrist.position[c];
      th(i, c) = p.thumb_positions[i][c];
    }
    wo(i, 0) = q.w;
    wo(i, 1) = q.x;
    wo(i, 2) = q.y;
    wo(i, 3) = q.z;
    for (int k = 0; k < kAnglesPerDigit; ++k) ta(i, k) = pose.angles[kThumb][k];
    for (int f = 0; f < kFingerCount; ++f) {
      for (int k = 0; k < kAnglesPerDigit; ++k) fa(i, f, k) = pose.angles[f][k];
      for (int c = 0; c < 3; ++c) tp(i, f, c) = p.fingertip_positions[i][f][c];
      st(i, f) = static_cast<int32_t>(p.finger_states[i][f]);
      fn(i, f) = p.finger_notes[i][f];
    }
    const BowFrame& bow = p.bow[i];
    for (int row = 0; row < 4; ++row) {
      for (int col = 0; col < 4; ++col) bp(i, row, col) = bow.pose[col][row];
    }
    bx(i) = bow.position;
    bv(i) = bow.velocity_mps;
    bs(i, 0) = bow.strings[0];
    bs(i, 1) = bow.strings[1];
    for (int k = 0; k < kGTermCount; ++k) g(i, k) = p.g_terms[i][k];
    ev(i) = p.evaluations[i];
    it(i) = p.iterations[i];
    fe(i) = p.feasible[i] != 0;
    tr(i) = p.thumb_residual_m[i];
    ws(i) = static_cast<int32_t>(p.wrist_source[i]);
  }
  const py::ssize_t m = static_cast<py::ssize_t>(p.notes.size());
  auto onset = Empty<double>({m});
  auto duration = Empty<double>({m});
  auto pitch = Empty<int32_t>({m});
  auto string = Empty<int32_t>({m});
  auto finger = Empty<int32_t>({m});
  auto position = Empty<int32_t>({m});
  auto frame = Empty<int32_t>({m});
  auto late = Empty<bool>({m});
  for (py::ssize_t j = 0; j < m; ++j) {
    const FingeredNote& note = p.notes[j];
    onset.mutable_at(j) = note.onset_s;
    duration.mutable_at(j) = note.duration_s;
    pitch.mutable_at(j) = note.pitch_midi;
    string.mutable_at(j) = note.string;
    finger.mutable_at(j) = note.finger;
    position.mutable_at(j) = note.position;
    frame.mutable_at(j) = note.hand_frame;
    late.mutable_at(j) = p.late[j] != 0;
  }
  py::dict notes;
  notes["onset_s"] = onset;
  notes["duration_s"] = duration;
  notes["pitch"] = pitch;
  notes["string"] = string;
  notes["finger"] = finger;
  notes["position"] = position;
  notes["hand_frame"] = frame;
  notes["late"] = late;
  py::list names;
  for (std::string_view name : kGTermNames) names.append(std::string(name));

  py::dict out;
  out["fps"] = p.fps;
  out["time"] = time;
  out["wrist_position"] = wrist_position;
  out["wrist_orientation"] = wrist_orientation;
  out["finger_angles"] = finger_angles;
  out["thumb_angles"] = thumb_angles;
  out["fingertip_positions"] = tips;
  out["thumb_position"] = thumb_position;
  out["finger_states"] = states;
  out["finger_notes"] = finger_notes;
  out["bow_pose"] = bow_pose;
  out["bow_position"] = bow_position;
  out["bow_velocity"] = bow_velocity;
  out["bow_string"] = bow_string;
  out["g_terms"] = g_terms;
  out["g_term_names"] = py::tuple(names);
  out["evaluations"] = evaluations;
  out["iterations"] = iterations;
  out["feasible"] = feasible;
  out["thumb_residual_m"] = thumb_residual;
  out["wrist_source"] = wrist_source;
  out["notes"] = notes;
  out["refingerings"] = p.refingerings;
  out["refingered_notes"] = p.refingered_notes;
  out["infeasible_frames"] = p.infeasible_frames;
  out["approached_jumps"] = p.approached_jumps;
  out["late_arrivals"] = p.late_arrivals;
  return out;
}

}  // namespace

void BindMotion(py::module_& m) {
  py::class_<TimelineOptions>(m, "TimelineOptions",
                              "Settings of the active-finger timeline (seconds, metres).")
      .def(py::init<>())
      .def_readwrite("push_time_s", &TimelineOptions::push_time_s)
      .def_readwrite("hover_height_m", &TimelineOptions::hover_height_m)
      .def_readwrite("post_fly_lift_m", &TimelineOptions::post_fly_lift_m)
      .def_readwrite("post_fly_time_s", &TimelineOptions::post_fly_time_s)
      .def_readwrite("flight_arc_height_m", &TimelineOptions::flight_arc_height_m)
      .def_readwrite("idle_height_m", &TimelineOptions::idle_height_m)
      .def_readwrite("min_sound_fraction", &TimelineOptions::min_sound_fraction)
      .def_readwrite("shift_speed_fraction", &TimelineOptions::shift_speed_fraction)
      .def_readwrite("fastest_shift_fraction", &TimelineOptions::fastest_shift_fraction)
      .def_readwrite("shift_min_sound_fraction", &TimelineOptions::shift_min_sound_fraction)
      .def_readwrite("keep_fingers_down", &TimelineOptions::keep_fingers_down)
      .def_readwrite("kept_down_spacing_m", &TimelineOptions::kept_down_spacing_m)
      .def("validate", &TimelineOptions::Validate,
           "Raise ValueError naming the first bad setting.");

  py::class_<BowOptions>(m, "BowOptions", "Settings of the bowing (metres, seconds).")
      .def(py::init<>())
      .def_readwrite("bow_length_m", &BowOptions::bow_length_m)
      .def_readwrite("hair_length_m", &BowOptions::hair_length_m)
      .def_readwrite("bridge_distance_m", &BowOptions::bridge_distance_m)
      .def_readwrite("max_bow_speed_mps", &BowOptions::max_bow_speed_mps)
      .def_readwrite("crossing_time_s", &BowOptions::crossing_time_s)
      .def("validate", &BowOptions::Validate, "Raise ValueError naming the first bad setting.");

  py::class_<SynthesisOptions>(m, "SynthesisOptions",
                               "Settings of the synthesis: frame rate and each stage's options.")
      .def(py::init<>())
      .def_readwrite("fps", &SynthesisOptions::fps, "Frames per second, (0, 1000].")
      .def_readwrite("timeline", &SynthesisOptions::timeline)
      .def_readwrite("bow", &SynthesisOptions::bow)
      .def_readwrite("wrist", &SynthesisOptions::wrist)
      .def_readwrite("thumb_between_fingers", &SynthesisOptions::thumb_between_fingers)
      .def_readwrite("thumb_slide_m", &SynthesisOptions::thumb_slide_m)
      .def_readwrite("wrist_top_turn_rate_rad_s", &SynthesisOptions::wrist_top_turn_rate_rad_s)
      .def_readwrite("settle_frames", &SynthesisOptions::settle_frames)
      .def_readwrite("max_refingerings", &SynthesisOptions::max_refingerings)
      .def_readwrite("networks", &SynthesisOptions::networks, "NN mode's settings.")
      .def("validate", &SynthesisOptions::Validate,
           "Raise ValueError naming the first bad setting.");

  m.def(
      "synthesize",
      [](const IntArg& pitch, const DoubleArg& onset_s, const DoubleArg& duration_s,
         const DoubleArg& velocity, const IntArg& chord, const IntArg& slur,
         const IntArg& score_string, const IntArg& score_finger, const IntArg& string,
         const IntArg& finger, const IntArg& position, const IntArg& hand_frame,
         const std::optional<SynthesisOptions>& synthesis_options,
         const std::optional<HandModel>& hand_model, const std::optional<ViolinModel>& violin_model,
         const std::optional<FingeringOptions>& fingering_options, bool search_again,
         const std::optional<std::function<void(int, int)>>& progress,
         const WristNetworks* networks) {
        const IntArray pitches = Ints(pitch, "pitch");
        RequireShape(pitches, "pitch", {-1}, "(M,)");
        const py::ssize_t m = pitches.shape(0);
        const std::vector<int> p(pitches.data(), pitches.data() + m);
        const auto on = DoubleColumn(onset_s, "onset_s", m);
        const auto du = DoubleColumn(duration_s, "duration_s", m);
        const auto ve = DoubleColumn(velocity, "velocity", m);
        const auto ch = IntColumn(chord, "chord", m);
        const auto sl = IntColumn(slur, "slur", m);
        const auto ss = IntColumn(score_string, "score_string", m);
        const auto sf = IntColumn(score_finger, "score_finger", m);
        const auto st = IntColumn(string, "string", m);
        const auto fi = IntColumn(finger, "finger", m);
        const auto po = IntColumn(position, "position", m);
        const auto fr = IntColumn(hand_frame, "hand_frame", m);
        const HandModel hand = hand_model ? *hand_model : HandModel::Adult();
        const ViolinModel violin = violin_model.value_or(ViolinModel());
        const SynthesisOptions options = synthesis_options.value_or(SynthesisOptions());
        std::vector<FingeredNote> notes(m);
        std::vector<FingeringNote> score(m);
        for (py::ssize_t j = 0; j < m; ++j) {
          notes[j] = {on[j], du[j], p[j], st[j], fi[j], po[j], fr[j], ch[j], sl[j]};
          score[j] = {p[j], on[j], du[j], ve[j], ch[j], ss[j], sf[j]};
        }
        Refingering refingering;
        if (search_again) {
          refingering = SearchRefingering(
              FingeringModel::From(hand, violin, fingering_options.value_or(FingeringOptions())),
              score);
        }
        // Called without the GIL every few frames: a pending Ctrl-C (or any signal handler
        // that raises) stops the synthesis with its exception, progress or not.
        const SynthesisProgress report = [&progress](int done, int total) {
          py::gil_scoped_acquire acquire;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          if (progress) (*progress)(done, total);
        };
        Performance performance;
        {
          py::gil_scoped_release release;
          performance =
              Synthesize(hand, violin, std::move(notes), options, refingering, report, networks);
        }
        return ToDict(performance);
      },
      py::arg("pitch"), py::arg("onset_s"), py::arg("duration_s"), py::arg("velocity"),
      py::arg("chord"), py::arg("slur"), py::arg("score_string"), py::arg("score_finger"),
      py::arg("string"), py::arg("finger"), py::arg("position"), py::arg("hand_frame"),
      py::arg("options") = py::none(), py::arg("hand") = py::none(), py::arg("violin") = py::none(),
      py::arg("fingering_options") = py::none(), py::arg("search_again") = true,
      py::arg("progress") = py::none(), py::arg("networks") = py::none(),
      "The optimisation mode, or with `networks` (WristNetworks) NN mode: notes (M,) arrays "
      "(score: pitch, onset_s, duration_s, velocity, "
      "chord, slur, the score's own string/finger marks or -1; fingering: string, finger, "
      "position, hand_frame or -1) -> a dict of per-frame arrays (N frames at options.fps from "
      "time 0; shapes as in violinhand.Performance), per-note fingering ('notes') and "
      "diagnostics. With search_again, a frame that cannot be made feasible makes the "
      "fingering search forbid that placement and search again (fingering_options, None = "
      "the defaults); hand None = the adult hand; wrist_source (N,) codes: 0 optimised, "
      "1 networks, 2 networks then polished, 3 drifting to the rest pose, 4 approaching a jump; "
      "progress(done, total) is called now and then. Runs without the GIL; a signal (Ctrl-C: "
      "KeyboardInterrupt) stops it within a few frames.");
}

}  // namespace violinhand::bindings

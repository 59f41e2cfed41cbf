// The fingering effort model: the hand's span, the candidates of every note and the costs of
// the graph the solvers in fingering_search.cpp run over.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <stdexcept>
#include <string>

#include "violinhand/fingering.hpp"

namespace violinhand {
namespace {

// Semitones of each degree of a major scale above the open string, two octaves and more:
// position p puts the first finger on degree p (first position: the second degree).
constexpr int kMajorScaleSteps[7] = {2, 2, 1, 2, 2, 2, 1};

// The frame of first position: the index on the string's second degree, two semitones up.
constexpr int kFirstPositionFrame = 2;

// Below this the time between onsets is taken as this (grace notes): keeps the crossing
// factor finite.
constexpr double kShortestIoiS = 0.02;
// Below this the travel time of a shift is taken as this: a shift needs some time.
constexpr double kShortestTravelS = 1e-3;

// A finger's bit in Candidate::chord_fingers; an open string holds no finger.
constexpr uint8_t FingerBit(int finger) {
  return finger == kOpenString ? 0 : static_cast<uint8_t>(1u << finger);
}
// Sets of fingers 1..4 as bits.
constexpr int kFingerSets = 1 << (kLastFinger + 1);

void RequireNonNegative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("FingeringOptions.") + name +
                                " must be a finite number >= 0, got " + std::to_string(value));
  }
}

void RequirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("FingeringOptions.") + name +
                                " must be a finite number > 0, got " + std::to_string(value));
  }
}

// Effort of a hand opened by `opening_m` (negative: closed) against its comfortable opening
// and closing reaches.
double Stretch(const FingeringOptions& o, double opening_m, double opening_comfortable_m,
               double closing_comfortable_m) {
  const double r = opening_m / (opening_m >= 0.0 ? opening_comfortable_m : closing_comfortable_m);
  return (opening_m >= 0.0 ? o.stretch_weight : o.contraction_weight) * r * r;
}

std::string NoteText(int index, const FingeringNote& note) {
  return "note " + std::to_string(index) + " (pitch " + std::to_string(note.pitch_midi) + ")";
}

// Hand-frame Y of a finger's pad in the playing shape with abduction `abduction_rad`.
double PadAlongString(const DigitModel& digit, const HandSpanOptions& options,
                      double abduction_rad) {
  const glm::dvec3 pad = DigitPadInBase(
      digit, {options.playing_mcp_flexion_rad, abduction_rad, options.playing_pip_flexion_rad});
  return (digit.base_position + digit.base_orientation * pad).y;
}

}  // namespace

void HandSpan::Validate() const {
  if (!(pad_width_m > 0.0) || !std::isfinite(pad_width_m)) {
    throw std::invalid_argument("HandSpan.pad_width_m must be positive, got " +
                                std::to_string(pad_width_m));
  }
  for (int f = 0; f < kFingerCount; ++f) {
    const std::string finger = "[" + std::to_string(f) + "]";
    if (!std::isfinite(natural_m[f]) ||
        (f > 0 && !(natural_m[f] - natural_m[f - 1] > pad_width_m))) {
      throw std::invalid_argument("HandSpan.natural_m" + finger +
                                  " must be finite and lie more than a pad width beyond the "
                                  "previous finger's");
    }
    if (!(comfortable_back_m[f] > 0.0) || !(comfortable_forward_m[f] > 0.0) ||
        !(max_back_m[f] >= comfortable_back_m[f]) ||
        !(max_forward_m[f] >= comfortable_forward_m[f]) || !std::isfinite(max_back_m[f]) ||
        !std::isfinite(max_forward_m[f])) {
      throw std::invalid_argument("HandSpan reaches" + finger +
                                  " must be positive and finite, with max >= comfortable");
    }
  }
}

double HandSpan::OpeningComfortable(int finger) const {
  return finger == 1 ? comfortable_back_m[0] : comfortable_forward_m[finger - 1];
}

double HandSpan::OpeningMax(int finger) const {
  return finger == 1 ? max_back_m[0] : max_forward_m[finger - 1];
}

double HandSpan::ClosingComfortable(int finger, double posture_scale) const {
  return posture_scale * (finger == 1
                              ? natural_m[1] - pad_width_m
                              : natural_m[finger - 1] - natural_m[finger - 2] - pad_width_m);
}

double HandSpan::ClosingMax(int finger, double posture_scale) const {
  const double touching =
      posture_scale * (finger == 1 ? natural_m[1] - pad_width_m
                                   : natural_m[finger - 1] - (finger - 1) * pad_width_m);
  const double reach_ratio = OpeningMax(finger) / OpeningComfortable(finger);
  return std::min(touching, reach_ratio * ClosingComfortable(finger, posture_scale));
}

HandSpan FingeringHandSpan(const HandModel& hand, const HandSpanOptions& options) {
  hand.Validate();
  if (!(options.comfortable_share > 0.0 && options.comfortable_share <= 1.0)) {
    throw std::invalid_argument("HandSpanOptions.comfortable_share must lie in (0, 1], got " +
                                std::to_string(options.comfortable_share));
  }
  HandSpan span;
  const double index_natural = PadAlongString(hand.digits[kIndex], options, 0.0);
  for (int f = 0; f < kFingerCount; ++f) {
    const DigitModel& digit = hand.digits[f];
    if (!WithinLimits(digit,
                      {options.playing_mcp_flexion_rad, 0.0, options.playing_pip_flexion_rad})) {
      throw std::invalid_argument("HandSpanOptions: the playing shape is outside the " +
                                  digit.name + " finger's joint ranges");
    }
    const double natural = PadAlongString(digit, options, 0.0);
    const auto reach = [&](double share, double* back, double* forward) {
      const double a = PadAlongString(digit, options, share * digit.abduction1.min_rad);
      const double b = PadAlongString(digit, options, share * digit.abduction1.max_rad);
      *back = natural - std::min(a, b);
      *forward = std::max(a, b) - natural;
    };
    span.natural_m[f] = natural - index_natural;
    reach(options.comfortable_share, &span.comfortable_back_m[f], &span.comfortable_forward_m[f]);
    reach(1.0, &span.max_back_m[f], &span.max_forward_m[f]);
    span.pad_width_m += 2.0 * digit.pad_radius_m / kFingerCount;
  }
  span.Validate();
  return span;
}

void FingeringOptions::Validate() const {
  RequireNonNegative(stretch_weight, "stretch_weight");
  RequireNonNegative(contraction_weight, "contraction_weight");
  RequireNonNegative(position_weight_per_cm, "position_weight_per_cm");
  RequireNonNegative(beyond_heel_weight_per_cm, "beyond_heel_weight_per_cm");
  RequireNonNegative(outside_first_position_weight, "outside_first_position_weight");
  RequireNonNegative(open_sustain_weight, "open_sustain_weight");
  RequirePositive(open_sustain_s, "open_sustain_s");
  RequireNonNegative(open_loud_weight, "open_loud_weight");
  if (!(open_loud_velocity >= 0.0 && open_loud_velocity < 1.0)) {
    throw std::invalid_argument("FingeringOptions.open_loud_velocity must lie in [0, 1), got " +
                                std::to_string(open_loud_velocity));
  }
  RequireNonNegative(shift_weight, "shift_weight");
  RequireNonNegative(shift_weight_per_cm, "shift_weight_per_cm");
  RequireNonNegative(shift_speed_weight, "shift_speed_weight");
  if (!(shift_free_discount >= 0.0 && shift_free_discount < 1.0)) {
    throw std::invalid_argument("FingeringOptions.shift_free_discount must lie in [0, 1), got " +
                                std::to_string(shift_free_discount));
  }
  RequirePositive(shift_free_full_s, "shift_free_full_s");
  if (!(shift_hold_share >= 0.0 && shift_hold_share <= 1.0)) {
    throw std::invalid_argument("FingeringOptions.shift_hold_share must lie in [0, 1], got " +
                                std::to_string(shift_hold_share));
  }
  RequireNonNegative(crossing_weight, "crossing_weight");
  RequireNonNegative(crossing_skip_weight, "crossing_skip_weight");
  RequireNonNegative(crossing_fast_ioi_s, "crossing_fast_ioi_s");
  RequireNonNegative(same_finger_weight, "same_finger_weight");
  RequireNonNegative(same_finger_fifth_weight, "same_finger_fifth_weight");
  RequireNonNegative(broken_double_stop_weight, "broken_double_stop_weight");
  RequireNonNegative(broken_string_pair_change_weight, "broken_string_pair_change_weight");
}

FingeringModel FingeringModel::From(const HandModel& hand, const ViolinModel& violin,
                                    const FingeringOptions& options,
                                    const HandSpanOptions& span_options) {
  FingeringModel model;
  model.violin = violin;
  model.span = FingeringHandSpan(hand, span_options);
  model.wrist_top_speed_mps = hand.wrist_top_speed_mps;
  model.options = options;
  model.Validate();
  return model;
}

void FingeringModel::Validate() const {
  violin.Validate();
  span.Validate();
  options.Validate();
  if (!(wrist_top_speed_mps > 0.0) || !std::isfinite(wrist_top_speed_mps)) {
    throw std::invalid_argument("FingeringModel.wrist_top_speed_mps must be positive, got " +
                                std::to_string(wrist_top_speed_mps));
  }
}

int PositionNumber(int frame_semitones) {
  if (frame_semitones < 1) {
    throw std::out_of_range("frame must be >= 1 semitone, got " + std::to_string(frame_semitones));
  }
  int degree = kFirstPositionFrame;
  int position = 1;
  while (degree < frame_semitones) {
    degree += kMajorScaleSteps[position % 7];
    ++position;
  }
  return position;
}

FingeringGraph::FingeringGraph(const FingeringModel& model, const std::vector<FingeringNote>& notes,
                               const std::vector<ForbiddenPlacement>& forbidden)
    : model_(model) {
  model_.Validate();
  highest_semitone_ = HighestSemitone(model_.violin);
  if (highest_semitone_ >= kMaxFrames) {
    throw std::invalid_argument("the fingerboard reaches " + std::to_string(highest_semitone_) +
                                " semitones; at most " + std::to_string(kMaxFrames - 1) +
                                " are supported");
  }
  frame_x_m_.resize(highest_semitone_ + 1);
  posture_scale_.resize(highest_semitone_ + 1);
  const double first_semitone = StopDistance(model_.violin, kFirstPositionFrame + 1) -
                                StopDistance(model_.violin, kFirstPositionFrame);
  for (int s = 0; s <= highest_semitone_; ++s) {
    frame_x_m_[s] = StopDistance(model_.violin, s);
    posture_scale_[s] =
        (StopDistance(model_.violin, s + 1) - StopDistance(model_.violin, s)) / first_semitone;
  }

  for (size_t i = 0; i < notes.size(); ++i) {
    const FingeringNote& note = notes[i];
    const int index = static_cast<int>(i);
    const int lowest = model_.violin.open_pitch_midi[kStringG];
    const int highest = model_.violin.open_pitch_midi[kStringE] + highest_semitone_;
    if (note.pitch_midi < lowest || note.pitch_midi > highest) {
      throw std::invalid_argument(NoteText(index, note) +
                                  " cannot be played on this violin: " + "pitches must lie in " +
                                  std::to_string(lowest) + ".." + std::to_string(highest));
    }
    if (!std::isfinite(note.onset_s) || !(note.duration_s > 0.0) ||
        !std::isfinite(note.duration_s)) {
      throw std::invalid_argument(
          NoteText(index, note) + ": onset must be finite and duration finite and > 0, got " +
          std::to_string(note.onset_s) + " s, " + std::to_string(note.duration_s) + " s");
    }
    if (i > 0 && note.onset_s < notes[i - 1].onset_s) {
      throw std::invalid_argument(NoteText(index, note) + ": onsets must not decrease, got " +
                                  std::to_string(note.onset_s) + " s after " +
                                  std::to_string(notes[i - 1].onset_s) + " s");
    }
    if (!(note.velocity >= 0.0 && note.velocity <= 1.0)) {
      throw std::invalid_argument(NoteText(index, note) + ": velocity must lie in 0..1, got " +
                                  std::to_string(note.velocity));
    }
    if (note.string < -1 || note.string >= kStringCount) {
      throw std::invalid_argument(NoteText(index, note) + ": string must be -1 (free) or 0..3, " +
                                  "got " + std::to_string(note.string));
    }
    if (note.finger < -1 || note.finger > kLastFinger) {
      throw std::invalid_argument(NoteText(index, note) + ": finger must be -1 (free) or 0..4, " +
                                  "got " + std::to_string(note.finger));
    }
  }

  // Serial order: each chord's notes lowest first, as a violinist breaks a chord.
  order_.reserve(notes.size());
  std::vector<int> group;  // per serial note: which chord (or single note) it belongs to
  group.reserve(notes.size());
  for (size_t i = 0; i < notes.size();) {
    size_t end = i + 1;
    if (notes[i].chord >= 0) {
      while (end < notes.size() && notes[end].chord == notes[i].chord) ++end;
    }
    if (end - i > static_cast<size_t>(kStringCount)) {
      throw std::invalid_argument(NoteText(static_cast<int>(i), notes[i]) + " begins a chord of " +
                                  std::to_string(end - i) + " notes; a violin stops at most 4");
    }
    const size_t first = order_.size();
    for (size_t j = i; j < end; ++j) {
      order_.push_back(static_cast<int>(j));
      group.push_back(static_cast<int>(i));
    }
    std::stable_sort(order_.begin() + first, order_.end(),
                     [&](int a, int b) { return notes[a].pitch_midi < notes[b].pitch_midi; });
    i = end;
  }
  for (const int i : order_) pitch_.push_back(notes[i].pitch_midi);
  BuildEdges(notes, group);
  BuildCandidates(notes, forbidden);
}

void FingeringGraph::BuildEdges(const std::vector<FingeringNote>& notes,
                                const std::vector<int>& group) {
  const FingeringOptions& o = model_.options;
  const int n = note_count();
  edges_.assign(std::max(0, n - 1), Edge{});
  const auto note = [&](int k) -> const FingeringNote& { return notes[order_[k]]; };
  const auto in_chord = [&](int k, int l) { return group[k] == group[l]; };
  // Shift timing from serial note k to the next onset `next_onset_s`.
  const auto set_shift = [&](Edge& edge, int k, double next_onset_s) {
    const FingeringNote& a = note(k);
    const double gap = std::max(0.0, next_onset_s - a.onset_s - a.duration_s);
    for (int from_open = 0; from_open < 2; ++from_open) {
      const double free_s = gap + (from_open ? a.duration_s : 0.0);
      const double travel_s = gap + (from_open ? a.duration_s : o.shift_hold_share * a.duration_s);
      edge.discount[from_open] =
          1.0 - o.shift_free_discount * std::min(1.0, free_s / o.shift_free_full_s);
      const double v_scale = model_.wrist_top_speed_mps * std::max(travel_s, kShortestTravelS);
      edge.speed[from_open] = o.shift_speed_weight / (v_scale * v_scale);
    }
  };
  int chord_start = 0;  // serial index of the current chord's lowest note
  for (int k = 0; k + 1 < n; ++k) {
    Edge& edge = edges_[k];
    edge.same_pitch = note(k).pitch_midi == note(k + 1).pitch_midi;
    if (k == 0 || !in_chord(k - 1, k)) chord_start = k;
    edge.chord = in_chord(k, k + 1);
    edge.held_together = edge.chord;
    if (edge.chord) {
      // A shift inside a chord (from an open member to the stopped ones) happens before the
      // chord sounds: it has the time of the step into the chord, and an open member does
      // not free the hand (it sounds together with the rest).
      if (chord_start > 0) {
        set_shift(edge, chord_start - 1, note(chord_start).onset_s);
        edge.discount[1] = edge.discount[0];
        edge.speed[1] = edge.speed[0];
      } else {
        edge.discount = {1.0 - o.shift_free_discount, 1.0 - o.shift_free_discount};
        edge.speed = {0.0, 0.0};
      }
      continue;
    }
    const double ioi = std::max(kShortestIoiS, note(k + 1).onset_s - note(k).onset_s);
    edge.crossing_factor = 1.0 + o.crossing_fast_ioi_s / ioi;
    set_shift(edge, k, note(k + 1).onset_s);
  }

  // Broken double stops: runs of at least two successive pairs (k, k + 1) rising a third to
  // an octave, whose lower notes and upper notes each move by a step to the next pair.
  const auto single = [&](int k) {
    return (k == 0 || !edges_[k - 1].chord) && (k + 1 >= n || !edges_[k].chord);
  };
  const auto pair = [&](int k) {
    if (k + 1 >= n || !single(k) || !single(k + 1)) return false;
    const int interval = note(k + 1).pitch_midi - note(k).pitch_midi;
    return interval >= 3 && interval <= 12;
  };
  const auto step = [&](int k, int l) {
    const int d = std::abs(note(l).pitch_midi - note(k).pitch_midi);
    return d >= 1 && d <= 2;
  };
  const auto continues = [&](int k) {
    return pair(k) && pair(k + 2) && step(k, k + 2) && step(k + 1, k + 3);
  };
  for (int k = 0; k + 3 < n;) {
    if (!continues(k)) {
      ++k;
      continue;
    }
    edges_[k].broken_pair = true;
    while (k + 3 < n && continues(k)) {
      edges_[k + 1].broken_run = true;
      edges_[k + 2].broken_pair = true;
      k += 2;
    }
    k += 2;
  }
  for (Edge& edge : edges_) edge.held_together = edge.held_together || edge.broken_pair;
  for (int k = 0; k + 2 < n; ++k) {
    edges_[k].carries_chord_fingers = edges_[k].chord && edges_[k + 1].chord;
  }
  // String crossing before the edge's factor, by the number of strings crossed.
  std::array<double, kStringCount> crossing_by_strings{};
  for (int crossed = 1; crossed < kStringCount; ++crossed) {
    crossing_by_strings[crossed] = o.crossing_weight + o.crossing_skip_weight * (crossed - 1);
  }
  for (Edge& edge : edges_) {
    edge.melody = !(edge.chord || edge.broken_pair || edge.broken_run);
    for (int crossed = 0; crossed < kStringCount; ++crossed) {
      edge.crossing[crossed] =
          edge.chord ? 0.0 : crossing_by_strings[crossed] * edge.crossing_factor;
    }
    for (int from_open = 0; from_open < 2; ++from_open) {
      edge.shift_fixed[from_open] = edge.discount[from_open] * o.shift_weight;
      edge.shift_per_m[from_open] = edge.discount[from_open] * o.shift_weight_per_cm * 100.0;
      const bool none = edge.chord || edge.same_pitch || from_open;
      edge.same_finger[from_open] = {none ? 0.0 : o.same_finger_weight,
                                     none ? 0.0 : o.same_finger_fifth_weight};
    }
  }
}

void FingeringGraph::BuildCandidates(const std::vector<FingeringNote>& notes,
                                     const std::vector<ForbiddenPlacement>& forbidden) {
  const int n = note_count();
  std::vector<int> serial_of(n);
  for (int k = 0; k < n; ++k) serial_of[order_[k]] = k;
  std::vector<std::vector<Placement>> forbidden_at(n);
  for (const ForbiddenPlacement& f : forbidden) {
    if (f.note < 0 || f.note >= n) {
      throw std::out_of_range("forbidden placement: note must lie in 0.." + std::to_string(n - 1) +
                              ", got " + std::to_string(f.note));
    }
    const Placement& p = f.placement;
    if (p.string < -1 || p.string >= kStringCount || p.finger < -1 || p.finger > kLastFinger ||
        p.position == 0 || p.position < -1) {
      throw std::invalid_argument(
          "forbidden placement of note " + std::to_string(f.note) +
          ": string must be -1 or 0..3, finger -1 or 0..4, position -1 or >= 1; got (" +
          std::to_string(p.string) + ", " + std::to_string(p.finger) + ", " +
          std::to_string(p.position) + ")");
    }
    forbidden_at[serial_of[f.note]].push_back(p);
  }

  const FingeringOptions& o = model_.options;
  const HandSpan& span = model_.span;
  const double first_position_x = frame_x_m_[kFirstPositionFrame];
  offsets_.assign(1, 0);
  std::vector<char> frame_used(highest_semitone_ + 1);
  for (int k = 0; k < n; ++k) {
    const FingeringNote& note = notes[order_[k]];
    const auto allowed = [&](const Candidate& c) {
      if (note.string >= 0 && c.string != note.string) return false;
      if (note.finger >= 0 && c.finger != note.finger) return false;
      for (const Placement& p : forbidden_at[k]) {
        if ((p.string < 0 || p.string == c.string) && (p.finger < 0 || p.finger == c.finger) &&
            (p.position < 0 || p.position == c.position)) {
          return false;
        }
      }
      return true;
    };
    // Frames an open string can carry: those the hand may have at the previous note.
    std::fill(frame_used.begin(), frame_used.end(), k == 0);
    frame_used[0] = 0;
    if (k > 0) {
      for (int c = offsets_[k - 1]; c < offsets_[k]; ++c) frame_used[candidates_[c].frame] = 1;
    }
    for (int s = 0; s < kStringCount; ++s) {
      const int semitones = note.pitch_midi - model_.violin.open_pitch_midi[s];
      if (semitones < 0 || semitones > highest_semitone_) continue;
      Candidate c;
      c.string = s;
      c.semitones = semitones;
      if (semitones == 0) {
        const double sustain = std::min(1.0, note.duration_s / o.open_sustain_s);
        const double loud =
            std::max(0.0, (note.velocity - o.open_loud_velocity) / (1.0 - o.open_loud_velocity));
        c.finger = kOpenString;
        c.unary = o.open_sustain_weight * sustain + o.open_loud_weight * loud;
        for (int frame = 1; frame <= highest_semitone_; ++frame) {
          if (!frame_used[frame]) continue;
          c.frame = frame;
          c.position = PositionNumber(frame);
          c.frame_x_m = frame_x_m_[frame];
          if (allowed(c)) candidates_.push_back(c);
        }
        continue;
      }
      const double x = frame_x_m_[semitones];
      for (int finger = 1; finger <= kLastFinger; ++finger) {
        const int f = finger - 1;
        c.finger = finger;
        for (int frame = 1; frame <= highest_semitone_; ++frame) {
          const double x_frame = frame_x_m_[frame];
          // Distance the pad opens the hand by (negative: closes it).
          const double scale = posture_scale_[frame];
          const double d = (finger == 1 ? -1.0 : 1.0) * (x - x_frame - scale * span.natural_m[f]);
          if (d > span.OpeningMax(finger) || -d > span.ClosingMax(finger, scale)) continue;
          c.frame = frame;
          c.position = PositionNumber(frame);
          c.frame_x_m = x_frame;
          c.unary = Stretch(o, d, span.OpeningComfortable(finger),
                            span.ClosingComfortable(finger, scale)) +
                    o.position_weight_per_cm * 100.0 * std::max(0.0, x_frame - first_position_x) +
                    o.beyond_heel_weight_per_cm * 100.0 *
                        std::max(0.0, x_frame - model_.violin.neck_length_m) +
                    (c.position > 1 ? o.outside_first_position_weight : 0.0);
          if (allowed(c)) candidates_.push_back(c);
        }
      }
    }
    if (k > 0 && edges_[k - 1].carries_chord_fingers) {
      // A middle note of a chord: each placement once per set of fingers the notes below it
      // can hold.
      std::array<bool, kFingerSets> held{};
      for (int c = offsets_[k - 1]; c < offsets_[k]; ++c) {
        held[candidates_[c].chord_fingers | FingerBit(candidates_[c].finger)] = true;
      }
      const std::vector<Candidate> placements(candidates_.begin() + offsets_[k], candidates_.end());
      candidates_.resize(offsets_[k]);
      for (Candidate c : placements) {
        for (int fingers = 0; fingers < kFingerSets; ++fingers) {
          if (!held[fingers]) continue;
          c.chord_fingers = static_cast<uint8_t>(fingers);
          candidates_.push_back(c);
        }
      }
    }
    offsets_.push_back(static_cast<int>(candidates_.size()));
  }
  // The fields a step reads, and each note's runs (one string, one finger), string by string.
  for (const Candidate& cand : candidates_) {
    hot_placement_.push_back({static_cast<uint8_t>(cand.string), static_cast<uint8_t>(cand.finger),
                              static_cast<uint8_t>(cand.semitones)});
    hot_unary_.push_back(cand.unary);
    hot_x_m_.push_back(cand.frame_x_m);
  }
  run_offsets_.clear();
  for (int k = 0; k < n; ++k) {
    int c = offsets_[k];
    for (int string = 0; string < kStringCount; ++string) {
      const int first = static_cast<int>(runs_.size());
      run_offsets_.push_back(first);
      for (; c < offsets_[k + 1] && candidates_[c].string == string; ++c) {
        const Candidate& cand = candidates_[c];
        const int b = c - offsets_[k];
        if (static_cast<int>(runs_.size()) == first || runs_.back().finger != cand.finger) {
          Run run;
          run.begin = run.end = b;
          run.x_low_m = run.x_high_m = cand.frame_x_m;
          run.string = static_cast<uint8_t>(string);
          run.finger = static_cast<uint8_t>(cand.finger);
          run.semitones = static_cast<uint8_t>(cand.semitones);
          run.frame_low = run.frame_high = static_cast<uint8_t>(cand.frame);
          runs_.push_back(run);
        }
        Run& run = runs_.back();
        run.end = b + 1;
        if (cand.frame < run.frame_low) {
          run.frame_low = static_cast<uint8_t>(cand.frame);
          run.x_low_m = cand.frame_x_m;
        }
        if (cand.frame > run.frame_high) {
          run.frame_high = static_cast<uint8_t>(cand.frame);
          run.x_high_m = cand.frame_x_m;
        }
      }
    }
  }
  run_offsets_.push_back(static_cast<int>(runs_.size()));
}

bool FingeringGraph::feasible() const {
  for (int k = 0; k < note_count(); ++k) {
    if (candidate_count(k) == 0) return false;
  }
  return true;
}

double FingeringGraph::ShiftCost(const Edge& edge, bool from_open, int frame_a, int frame_b) const {
  const double d = std::abs(frame_x_m_[frame_b] - frame_x_m_[frame_a]);
  const FingeringOptions& o = model_.options;
  return edge.discount[from_open] * (o.shift_weight + o.shift_weight_per_cm * 100.0 * d) +
         edge.speed[from_open] * d * d;
}

double FingeringGraph::PairStretch(const Candidate& a, const Candidate& b) const {
  const Candidate& low = a.finger < b.finger ? a : b;
  const Candidate& high = a.finger < b.finger ? b : a;
  const HandSpan& span = model_.span;
  const int p = low.finger - 1, q = high.finger - 1;
  const double natural = posture_scale_[low.frame] * (span.natural_m[q] - span.natural_m[p]);
  const double opening = (frame_x_m_[high.semitones] - frame_x_m_[low.semitones]) - natural;
  return Stretch(model_.options, opening,
                 span.comfortable_back_m[p] + span.comfortable_forward_m[q],
                 natural - posture_scale_[low.frame] * (q - p) * span.pad_width_m);
}

inline double FingeringGraph::Transition(const Edge& edge, const Candidate& a,
                                         const Candidate& b) const {
  const FingeringOptions& o = model_.options;
  // An open string carries the frame the hand has.
  if (b.finger == kOpenString && b.frame != a.frame) return kInfiniteEffort;
  const bool both_stopped = a.finger != kOpenString && b.finger != kOpenString;
  const bool same_finger = both_stopped && a.finger == b.finger;
  const bool fifth = same_finger && b.string == a.string + 1 && a.semitones == b.semitones;
  double cost = 0.0;
  if (edge.chord) {
    // Notes sounding together: strings rising one at a time, one frame once a note of the
    // chord is stopped, distinct fingers except one finger across two neighbouring strings
    // for a fifth. `held`: the fingers down in the chord up to a; a.chord_fingers those on
    // the strings below a's, none of them b's neighbour.
    if (b.string != a.string + 1) return kInfiniteEffort;
    const uint8_t held = a.chord_fingers | FingerBit(a.finger);
    if (b.chord_fingers != (edge.carries_chord_fingers ? held : 0)) return kInfiniteEffort;
    if (b.finger != kOpenString && held != 0 && a.frame != b.frame) return kInfiniteEffort;
    if (FingerBit(b.finger) & a.chord_fingers) return kInfiniteEffort;
    if (same_finger && !fifth) return kInfiniteEffort;
  } else {
    cost += CrossingCost(edge, a.string, b.string);
    if (same_finger && !edge.same_pitch) {
      cost += fifth ? o.same_finger_fifth_weight : o.same_finger_weight;
    }
    if (edge.broken_pair && (b.string != a.string + 1 ||
                             (both_stopped && (a.frame != b.frame || (same_finger && !fifth))))) {
      cost += o.broken_double_stop_weight;
    }
    if (edge.broken_run && b.string != a.string - 1) cost += o.broken_string_pair_change_weight;
  }
  if (edge.held_together && both_stopped && !same_finger) cost += PairStretch(a, b);
  if (a.frame != b.frame) cost += ShiftCost(edge, a.finger == kOpenString, a.frame, b.frame);
  return cost;
}

double FingeringGraph::TransitionCost(int k, int a, int b) const {
  return Transition(edges_[k], candidate(k, a), candidate(k + 1, b));
}

void FingeringGraph::StepCosts(int k, int a, double* costs) const {
  const Step step(*this, k, a);
  for (int r = first_run(k + 1, 0); r < first_run(k + 1, kStringCount); ++r) {
    step.RunCosts(run(r), costs + run(r).begin);
  }
}

double FingeringGraph::Step::GeneralCost(int b) const {
  const Candidate& to = graph_.candidate(k_ + 1, b);
  return graph_.Transition(graph_.edges_[k_], from_, to) + to.unary;
}

}  // namespace violinhand

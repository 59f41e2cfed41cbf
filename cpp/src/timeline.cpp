#include "violinhand/motion/timeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace violinhand {
namespace {

// Onsets closer than this are simultaneous (a chord or double stop), seconds.
constexpr double kSimultaneous_s = 1e-9;
// A smooth step s(u) = 3u^2 - 2u^3 peaks at 1.5 times its mean speed.
constexpr double kSmoothStepPeak = 1.5;

double SmoothStep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

void RequireAtLeast(double value, double low, const char* name) {
  if (!(value >= low) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("TimelineOptions.") + name + " must be a finite " +
                                "number >= " + std::to_string(low) + ", got " +
                                std::to_string(value));
  }
}

std::string NoteText(int index) { return "note " + std::to_string(index); }

// A stretch in which one finger holds one stop: one note, a repeated note, or a finger kept
// down behind later notes.
struct Contact {
  int finger = 0;          // 0..3
  int string = 0;          // the lower string for a fifth
  int second_string = -1;  // the upper string of a fifth
  int first_note = 0;
  double onset_s = 0.0;       // sound starts (the first note's onset)
  double last_onset_s = 0.0;  // onset of the last note it sounds
  double last_end_s = 0.0;    // end of the last note it sounds
  double end_s = 0.0;         // when the finger leaves (pull starts)
  double x_m = 0.0;           // stop distance from the nut
  int semitones = 0;
  int run = 0;                // hand position run of its first note
  bool kept_down = false;     // stayed down through at least one later note
  double kept_until_s = 0.0;  // end of the last note it sounds or stays down through
  glm::dvec3 pad{0.0};
  glm::dvec3 normal{0.0, 0.0, 1.0};
  double push_time_s = 0.0;
  double pull_time_s = 0.0;
  // The sound is never cut to end before this: just past the first frame at or after the
  // last onset, if that frame falls within the last note (else the last onset).
  double shown_until_s = 0.0;

  glm::dvec3 Hover(double height) const { return pad + height * normal; }
  bool OnString(int s) const { return s == string || s == second_string; }
  // Latest the sound may be cut back to: the last note keeps its minimum share.
  double EarliestEnd(double fraction, double next_event_s) const {
    return std::max(shown_until_s,
                    last_onset_s + fraction * std::min(last_end_s - last_onset_s,
                                                       next_event_s - last_onset_s));
  }
};

// Whether two notes are played with the hand in one place: the same position (and the
// same hand frame, where the fingering gives it).
bool SameHandPlace(const FingeredNote& a, const FingeredNote& b) {
  return a.position == b.position && a.hand_frame == b.hand_frame;
}

// A run of stopped notes in one hand position.
struct PositionRun {
  int first_note = 0;
  double start_s = 0.0;  // onset of its first stopped note
  double x_m = 0.0;      // the first finger's stop in this run
};

struct PlacedNote {
  int semitones = 0;
  StopPoint stop;
};

std::vector<PlacedNote> PlaceNotes(const ViolinModel& violin,
                                   const std::vector<FingeredNote>& notes) {
  std::vector<PlacedNote> placed(notes.size());
  for (size_t i = 0; i < notes.size(); ++i) {
    const FingeredNote& n = notes[i];
    const int index = static_cast<int>(i);
    // Written so that NaN fails every test.
    if (!(n.onset_s >= 0.0) || !(n.duration_s > 0.0) ||
        !(n.onset_s + n.duration_s <= kLongestPiece_s)) {
      throw std::invalid_argument(NoteText(index) + ": onset must be >= 0, duration > 0 and " +
                                  "the note must end within " + std::to_string(kLongestPiece_s) +
                                  " s, got onset " + std::to_string(n.onset_s) + ", duration " +
                                  std::to_string(n.duration_s));
    }
    if (i > 0 && n.onset_s < notes[i - 1].onset_s) {
      throw std::invalid_argument(NoteText(index) + ": onsets must not decrease, got " +
                                  std::to_string(n.onset_s) + " after " +
                                  std::to_string(notes[i - 1].onset_s));
    }
    if (n.string < 0 || n.string >= kStringCount) {
      throw std::invalid_argument(NoteText(index) + ": string must be 0..3, got " +
                                  std::to_string(n.string));
    }
    if (n.finger < 0 || n.finger > kFingerCount) {
      throw std::invalid_argument(NoteText(index) + ": finger must be 0 (open) .. 4, got " +
                                  std::to_string(n.finger));
    }
    if (n.position < 1) {
      throw std::invalid_argument(NoteText(index) + ": position must be >= 1, got " +
                                  std::to_string(n.position));
    }
    if (n.hand_frame < -1 || n.hand_frame > HighestSemitone(violin)) {
      throw std::invalid_argument(NoteText(index) + ": hand_frame must be -1 or 0.." +
                                  std::to_string(HighestSemitone(violin)) + ", got " +
                                  std::to_string(n.hand_frame));
    }
    const int semitones = n.pitch_midi - violin.open_pitch_midi[n.string];
    if (semitones < 0 || semitones > HighestSemitone(violin) ||
        (n.finger == 0) != (semitones == 0)) {
      throw std::invalid_argument(NoteText(index) + ": pitch " + std::to_string(n.pitch_midi) +
                                  " cannot be played on string " + std::to_string(n.string) +
                                  " with finger " + std::to_string(n.finger));
    }
    placed[i] = {semitones, StopPointOf(violin, n.string, semitones)};
  }
  return placed;
}

// The contacts in order of onset, built in one pass over the notes while each finger's
// last contact may still grow (a repeated stop, a finger kept down).
std::vector<Contact> BuildContacts(const std::vector<FingeredNote>& notes,
                                   const std::vector<PlacedNote>& placed,
                                   const TimelineOptions& options) {
  std::vector<Contact> contacts;
  std::array<int, kFingerCount> open{-1, -1, -1, -1};  // index into contacts, -1 none
  for (size_t j = 0; j < notes.size(); ++j) {
    const FingeredNote& n = notes[j];
    const PlacedNote& p = placed[j];
    const int played = n.finger - 1;  // -1: open string
    // Whether this note makes a finger that is down on another stop lift.
    for (int f = 0; f < kFingerCount; ++f) {
      if (open[f] < 0 || f == played) continue;
      Contact& c = contacts[open[f]];
      if (n.onset_s - c.last_onset_s < kSimultaneous_s) continue;  // a double stop
      const bool same_string = c.OnString(n.string);
      const bool ahead = same_string && n.finger > f + 1 &&
                         p.stop.x_m - c.x_m >= (n.finger - (f + 1)) * options.kept_down_spacing_m &&
                         p.stop.x_m > c.x_m && SameHandPlace(n, notes[c.first_note]);
      if (options.keep_fingers_down && ahead) {
        c.kept_down = true;
        c.kept_until_s = std::max(c.kept_until_s, n.onset_s + n.duration_s);
        continue;
      }
      // An open string or a stop behind the finger on its string: it lifts now. Otherwise
      // it lifts when its note ends, or now if it was kept down until now.
      if (c.kept_down) {
        c.end_s = n.onset_s;
      } else {
        c.end_s = same_string ? std::min(c.last_end_s, n.onset_s) : c.last_end_s;
      }
      open[f] = -1;
    }
    if (played < 0) continue;
    if (open[played] >= 0) {
      Contact& c = contacts[open[played]];
      if (n.onset_s - c.last_onset_s < kSimultaneous_s) {
        // One finger on two notes at once: only a fifth, across adjacent strings. A finger
        // already down on one of its stops (the note repeated into the fifth) lies across
        // both strings from its landing on: a prepared fifth.
        if (std::abs(n.string - c.string) != 1 || p.semitones != c.semitones ||
            c.second_string >= 0) {
          throw std::invalid_argument(NoteText(static_cast<int>(j)) + ": finger " +
                                      std::to_string(n.finger) + " already stops note " +
                                      std::to_string(c.first_note) +
                                      "; one finger stops two notes only as a fifth on adjacent "
                                      "strings");
        }
        const StopPoint& first = placed[c.first_note].stop;
        c.pad = 0.5 * (first.pad_target + p.stop.pad_target);
        c.normal = glm::normalize(first.surface_normal + p.stop.surface_normal);
        c.second_string = std::max(c.string, n.string);
        c.string = std::min(c.string, n.string);
        c.last_end_s = c.end_s = c.kept_until_s = std::max(c.last_end_s, n.onset_s + n.duration_s);
        continue;
      }
      if (c.second_string < 0 && c.string == n.string && c.semitones == p.semitones &&
          SameHandPlace(n, notes[c.first_note])) {
        // The same stop again: the finger stays down and the bow re-articulates.
        c.last_onset_s = n.onset_s;
        c.last_end_s = c.end_s = c.kept_until_s = std::max(c.last_end_s, n.onset_s + n.duration_s);
        continue;
      }
      // Needed on another stop: it leaves when its own note ends.
      c.end_s = c.last_end_s;
      open[played] = -1;
    }
    Contact c;
    c.finger = played;
    c.string = n.string;
    c.first_note = static_cast<int>(j);
    c.onset_s = c.last_onset_s = n.onset_s;
    c.last_end_s = c.end_s = c.kept_until_s = n.onset_s + n.duration_s;
    c.x_m = p.stop.x_m;
    c.semitones = p.semitones;
    c.pad = p.stop.pad_target;
    c.normal = p.stop.surface_normal;
    c.push_time_s = c.pull_time_s = options.push_time_s;
    open[played] = static_cast<int>(contacts.size());
    contacts.push_back(c);
  }
  for (int f = 0; f < kFingerCount; ++f) {
    if (open[f] >= 0) contacts[open[f]].end_s = contacts[open[f]].kept_until_s;
  }
  return contacts;
}

// Position runs of the stopped notes; `run_of_note` gets each note's run (-1 for open
// strings). The hand's place in a run is the fingering's hand frame when it gives one, else
// the first finger's stop averaged over the run's notes through kFingerSemitoneOffset.
std::vector<PositionRun> BuildRuns(const ViolinModel& violin,
                                   const std::vector<FingeredNote>& notes,
                                   const std::vector<PlacedNote>& placed,
                                   std::vector<int>& run_of_note) {
  std::vector<PositionRun> runs;
  std::vector<double> semitone_sum;
  std::vector<int> count;
  run_of_note.assign(notes.size(), -1);
  for (size_t j = 0; j < notes.size(); ++j) {
    if (notes[j].finger == 0) continue;
    if (runs.empty() || !SameHandPlace(notes[runs.back().first_note], notes[j])) {
      runs.push_back({static_cast<int>(j), notes[j].onset_s, 0.0});
      semitone_sum.push_back(0.0);
      count.push_back(0);
    }
    semitone_sum.back() += placed[j].semitones - kFingerSemitoneOffset[notes[j].finger - 1];
    ++count.back();
    run_of_note[j] = static_cast<int>(runs.size()) - 1;
  }
  for (size_t k = 0; k < runs.size(); ++k) {
    const int frame = notes[runs[k].first_note].hand_frame;
    runs[k].x_m =
        StopDistance(violin, frame >= 0 ? frame : std::max(0.0, semitone_sum[k] / count[k]));
  }
  return runs;
}

// Shifts between runs, each ending when the new run's first finger starts its push, as fast
// as the options let the wrist go; the fingers of the old position leave the strings first,
// cutting their notes short within the options' limit.
std::vector<HandShift> BuildShifts(const HandModel& hand, const std::vector<PositionRun>& runs,
                                   const TimelineOptions& options, std::vector<Contact>& contacts) {
  std::vector<HandShift> shifts;
  double previous_end_s = -1e300;
  for (size_t k = 1; k < runs.size(); ++k) {
    const double distance = std::abs(runs[k].x_m - runs[k - 1].x_m);
    if (distance < 1e-12) continue;
    const double end_s = runs[k].start_s - options.push_time_s;
    const double move_s =
        kSmoothStepPeak * distance / (options.shift_speed_fraction * hand.wrist_top_speed_mps);
    const double fastest_move_s = kSmoothStepPeak * distance /
                                  (options.fastest_shift_fraction * hand.wrist_top_speed_mps);
    // The hand leaves the old place only once each of its notes has sounded its least share
    // before a leap and that finger has lifted (at the latest as the new note's push begins):
    // no finger presses a stop of a place the hand has left.
    double earliest_s = std::max(previous_end_s, runs[k - 1].start_s);
    for (const Contact& c : contacts) {
      if (c.run != static_cast<int>(k) - 1) continue;
      earliest_s = std::max(
          earliest_s,
          c.EarliestEnd(options.shift_min_sound_fraction, runs[k].start_s) + c.pull_time_s);
    }
    double start_s = std::max(earliest_s, end_s - move_s);
    // The latest start from which the hand still gets there at its fastest.
    const double latest_start_s = std::max(earliest_s, end_s - fastest_move_s);
    double released_s = start_s;
    for (Contact& c : contacts) {
      if (c.run >= static_cast<int>(k) || c.end_s + c.pull_time_s <= start_s) continue;
      double cut = std::max(start_s - c.pull_time_s,
                            c.EarliestEnd(options.min_sound_fraction, runs[k].start_s));
      if (cut + c.pull_time_s > latest_start_s) {
        // Even the fastest shift would start too late: the finger leaves its note earlier,
        // as a violinist does before a leap.
        cut = std::max(latest_start_s - c.pull_time_s,
                       c.EarliestEnd(options.shift_min_sound_fraction, runs[k].start_s));
      }
      c.end_s = std::min(c.end_s, cut);
      released_s = std::max(released_s, c.end_s + c.pull_time_s);
    }
    // Past the notes' limit the move starts later and runs faster, up to the fastest; a
    // shift with no time left at all starts as the old fingers lift (and arrives late).
    start_s = std::max(start_s, std::min(released_s, end_s - fastest_move_s));
    start_s = std::min(std::max(start_s, earliest_s), end_s);
    shifts.push_back({start_s, end_s, runs[k - 1].x_m, runs[k].x_m});
    previous_end_s = end_s;
  }
  return shifts;
}

// Idle pad point of finger `f` over `string` when the hand is at `hand_x_m`: its place in
// the position, idle_height_m above the string.
glm::dvec3 IdlePoint(const ViolinModel& violin, int f, int string, double hand_x_m,
                     const TimelineOptions& options) {
  const double semitones = SemitonesAt(violin, hand_x_m) + kFingerSemitoneOffset[f];
  const int n = std::clamp(static_cast<int>(std::lround(semitones)), 0, HighestSemitone(violin));
  const StopPoint stop = StopPointOf(violin, string, n);
  return stop.pad_target + options.idle_height_m * stop.surface_normal;
}

FingerSegment Segment(FingerState state, double start_s, double end_s, const glm::dvec3& from,
                      const glm::dvec3& to, const Contact& c) {
  FingerSegment s;
  s.state = state;
  s.start_s = start_s;
  s.end_s = end_s;
  s.from = from;
  s.to = to;
  s.string = c.string;
  s.note = c.first_note;
  return s;
}

// Bulge of a flight's parabola: along the stop's normal made perpendicular to the chord, as
// high as the options say for a flight across the strings and less the more the flight runs
// along the normal (none straight down).
void SetBulge(double arc_height_m, FingerSegment& s) {
  const glm::dvec3 chord = s.to - (s.has_via ? s.via : s.from);
  const double length = glm::length(chord);
  glm::dvec3 bulge = s.stop_normal;
  if (length > 0.0) bulge -= glm::dot(bulge, chord) / (length * length) * chord;
  const double share = glm::length(bulge);  // sine of the angle between chord and normal
  s.arc_height_m = share > 1e-9 ? share * arc_height_m : 0.0;
  s.arc_direction = share > 1e-9 ? bulge / share : glm::dvec3(0.0);
}

// Points along a flight at which its path is checked against the instrument.
constexpr int kRouteChecks = 24;
// A flight that needs to round the fingerboard passes its edge this far out, metres.
constexpr double kEdgeClearance_m = 0.005;

// Routes a flight: the parabola from `from` if it stays outside the fingerboard and neck,
// else first straight up beside the fingerboard's edge on the fingertip's side.
void RouteFlight(const ViolinModel& violin, double arc_height_m, FingerSegment& s) {
  s.has_via = false;
  SetBulge(arc_height_m, s);
  FingerSegment timed = s;
  timed.start_s = 0.0;
  timed.end_s = 1.0;
  bool clear = true;
  for (int i = 1; i < kRouteChecks && clear; ++i) {
    clear =
        SignedDistanceToInstrument(violin, SegmentPoint(timed, double(i) / kRouteChecks)) >= 0.0;
  }
  if (clear) return;
  const double x = std::max(s.from.x, 0.0);
  const double side = s.from.y < 0.0 ? -1.0 : 1.0;
  s.via = glm::dvec3(s.from.x, side * (0.5 * FingerboardWidth(violin, x) + kEdgeClearance_m),
                     std::max(s.from.z, s.to.z));
  s.has_via = true;
  SetBulge(arc_height_m, s);
}

// The pre-fly path from `from` to above the stop of `c`, routed round the instrument; its
// times are set by the caller.
FingerSegment Flight(const ViolinModel& violin, const glm::dvec3& from, const Contact& c,
                     const TimelineOptions& options) {
  FingerSegment s =
      Segment(FingerState::kPreFly, 0.0, 0.0, from, c.Hover(options.hover_height_m), c);
  s.stop_normal = c.normal;
  RouteFlight(violin, options.flight_arc_height_m, s);
  return s;
}

// Time a flight takes at the fingertip's top speed.
double FlightTime(const FingerSegment& flight, double top_speed_mps) {
  return PathLength(flight) / top_speed_mps;
}

// Appends the flight to contact `c`, ending where its push starts. It starts when just
// enough time remains at the fingertip's top speed, or with a shift that moves the hand
// under it if that is earlier (the finger then travels with the hand), never before
// `earliest_s`; `rest(t)` is where the idle fingertip is at time t.
template <typename Rest>
void AppendFlightTo(const Timeline& timeline, const Contact& c, double earliest_s, const Rest& rest,
                    const TimelineOptions& options, std::vector<FingerSegment>& out) {
  const double end_s = c.onset_s - c.push_time_s;
  if (!(end_s > earliest_s)) return;
  const double speed = timeline.fingertip_top_speed_mps;
  double start_s =
      end_s - std::max(options.min_flight_time_s,
                       FlightTime(Flight(timeline.violin, rest(end_s), c, options), speed));
  for (const HandShift& shift : timeline.shifts) {
    if (shift.start_s < end_s && shift.end_s > start_s) start_s = std::min(start_s, shift.start_s);
  }
  start_s = std::max(start_s, earliest_s);
  FingerSegment flight = Flight(timeline.violin, rest(start_s), c, options);
  flight.start_s = std::max(
      earliest_s,
      std::min(start_s, end_s - std::max(options.min_flight_time_s, FlightTime(flight, speed))));
  flight.end_s = end_s;
  if (flight.end_s > flight.start_s && FlightTime(flight, speed) > 0.0) out.push_back(flight);
}

}  // namespace

void TimelineOptions::Validate() const {
  RequireAtLeast(push_time_s, 1e-4, "push_time_s");
  RequireAtLeast(hover_height_m, 1e-4, "hover_height_m");
  RequireAtLeast(post_fly_lift_m, 0.0, "post_fly_lift_m");
  RequireAtLeast(post_fly_time_s, 0.0, "post_fly_time_s");
  RequireAtLeast(flight_arc_height_m, 0.0, "flight_arc_height_m");
  RequireAtLeast(idle_height_m, 0.0, "idle_height_m");
  RequireAtLeast(shift_speed_fraction, 1e-3, "shift_speed_fraction");
  RequireAtLeast(fastest_shift_fraction, 1e-3, "fastest_shift_fraction");
  RequireAtLeast(min_flight_time_s, 0.0, "min_flight_time_s");
  RequireAtLeast(kept_down_spacing_m, 0.0, "kept_down_spacing_m");
  if (!(min_sound_fraction >= 0.0 && min_sound_fraction < 1.0)) {
    throw std::invalid_argument("TimelineOptions.min_sound_fraction must lie in [0, 1), got " +
                                std::to_string(min_sound_fraction));
  }
  if (shift_speed_fraction > 1.0 || fastest_shift_fraction > 1.0 ||
      shift_speed_fraction > fastest_shift_fraction) {
    throw std::invalid_argument(
        "TimelineOptions.shift_speed_fraction and fastest_shift_fraction must lie in (0, 1], "
        "the first no larger, got " + std::to_string(shift_speed_fraction) + " and " +
        std::to_string(fastest_shift_fraction));
  }
  if (!(shift_min_sound_fraction >= 0.0 && shift_min_sound_fraction <= min_sound_fraction)) {
    throw std::invalid_argument(
        "TimelineOptions.shift_min_sound_fraction must lie in [0, min_sound_fraction], got " +
        std::to_string(shift_min_sound_fraction));
  }
}

double FlightLength(const glm::dvec3& from, const glm::dvec3& to, double arc_height_m) {
  // The path p(u) = from + u c + 4 h u (1 - u) b with b a unit vector normal to c has speed
  // sqrt(|c|^2 + k^2 (1 - 2u)^2), k = 4h: its integral over [0, 1] in closed form.
  const double c = glm::length(to - from);
  const double k = 4.0 * arc_height_m;
  if (c < 1e-15) return 0.5 * k;  // straight up and back down
  if (k < 1e-15) return c;
  return 0.5 * std::sqrt(c * c + k * k) + c * c / (2.0 * k) * std::asinh(k / c);
}

namespace {

// Parameter u of the point at arc length `s` along the parabola of chord c and k = 4h, by
// Newton's method on the closed-form length (monotone in u).
double FlightParameterAt(double c, double k, double s) {
  const auto antiderivative = [&](double w) {
    return 0.5 * w * std::sqrt(c * c + k * k * w * w) + c * c / (2.0 * k) * std::asinh(k * w / c);
  };
  const double total = antiderivative(1.0);  // = FlightLength
  double u = std::clamp(s / total, 0.0, 1.0);
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double length = 0.5 * (total - antiderivative(1.0 - 2.0 * u));
    const double speed = std::sqrt(c * c + k * k * (1.0 - 2.0 * u) * (1.0 - 2.0 * u));
    const double step = (length - s) / speed;
    u = std::clamp(u - step, 0.0, 1.0);
    if (std::abs(step) < 1e-14) break;
  }
  return u;
}

// Point of segment `s` of finger `f` at `time_s`: SegmentPoint, but a finger off the string
// while the hand shifts is carried along the strings (+x) with the hand (by the travel of
// HandPositionAt). From the moment its pad leaves the string (its pull's start) its pull and
// post-fly move by the travel since then; a pre-fly's path is that from `from` to `to` in
// the frame of the hand's position at its end (its start and rise moved by the travel
// during the flight), moved back by the travel still to come. Each starts where
// SegmentPoint has it; a pre-fly lands exactly on `to`.
glm::dvec3 CarriedPoint(const Timeline& timeline, int f, const FingerSegment& s, double time_s) {
  const std::vector<FingerSegment>& list = timeline.segments[f];
  const auto hand = [&](double t) { return timeline.HandPositionAt(t); };
  if (s.state == FingerState::kPull || s.state == FingerState::kPostFly) {
    double left_s = s.start_s;
    const size_t i = static_cast<size_t>(&s - list.data());
    if (s.state == FingerState::kPostFly && i > 0 && list[i - 1].state == FingerState::kPull &&
        list[i - 1].end_s == s.start_s) {
      left_s = list[i - 1].start_s;
    }
    glm::dvec3 point = SegmentPoint(s, time_s);
    point.x += hand(time_s) - hand(left_s);
    return point;
  }
  if (s.state != FingerState::kPreFly) return SegmentPoint(s, time_s);
  const double lead = hand(s.start_s) - hand(s.end_s);
  if (lead == 0.0) return SegmentPoint(s, time_s);
  FingerSegment carried = s;
  carried.from.x -= lead;
  carried.via.x -= lead;
  SetBulge(timeline.flight_arc_height_m, carried);
  glm::dvec3 point = SegmentPoint(carried, time_s);
  point.x += hand(time_s) - hand(s.end_s);
  return point;
}

}  // namespace

double PathLength(const FingerSegment& segment) {
  if (segment.state != FingerState::kPreFly) return glm::length(segment.to - segment.from);
  const glm::dvec3& start = segment.has_via ? segment.via : segment.from;
  const double rise = segment.has_via ? glm::length(segment.via - segment.from) : 0.0;
  return rise + FlightLength(start, segment.to, segment.arc_height_m);
}

glm::dvec3 SegmentPoint(const FingerSegment& segment, double time_s) {
  const double span = segment.end_s - segment.start_s;
  const double progress =
      span > 0.0 ? std::clamp((time_s - segment.start_s) / span, 0.0, 1.0) : 1.0;
  if (segment.state == FingerState::kSound) return segment.from;
  if (segment.state != FingerState::kPreFly) {
    return segment.from + progress * (segment.to - segment.from);
  }
  // At constant speed along the rise to `via` (if any), then the parabola.
  double s = progress * PathLength(segment);
  glm::dvec3 start = segment.from;
  if (segment.has_via) {
    const double rise = glm::length(segment.via - segment.from);
    if (s < rise) return segment.from + (s / rise) * (segment.via - segment.from);
    s -= rise;
    start = segment.via;
  }
  const double c = glm::length(segment.to - start);
  const double k = 4.0 * segment.arc_height_m;
  if (k <= 0.0 || c < 1e-15) {
    const double length = FlightLength(start, segment.to, segment.arc_height_m);
    const double u = length > 0.0 ? s / length : 1.0;
    return start + u * (segment.to - start) + k * u * (1.0 - u) * segment.arc_direction;
  }
  const double u = FlightParameterAt(c, k, s);
  return start + u * (segment.to - start) + k * u * (1.0 - u) * segment.arc_direction;
}

Timeline BuildTimeline(const ViolinModel& violin, const HandModel& hand,
                       const std::vector<FingeredNote>& notes, const TimelineOptions& options,
                       double fps) {
  violin.Validate();
  hand.Validate();
  options.Validate();
  if (!(fps == 0.0 || (fps > 0.0 && std::isfinite(fps)))) {
    throw std::invalid_argument("fps must be 0 (no frames) or a positive finite number, got " +
                                std::to_string(fps));
  }
  const std::vector<PlacedNote> placed = PlaceNotes(violin, notes);
  std::vector<Contact> contacts = BuildContacts(notes, placed, options);
  for (Contact& c : contacts) {
    c.shown_until_s = c.last_onset_s;
    if (fps == 0.0) continue;
    // The frame the physical checks read the arrival at, timed as the synthesis driver
    // times its frames; the sound outlasts it by a rounding margin.
    const double frame_s = std::ceil(c.last_onset_s * fps - 1e-9) * (1.0 / fps);
    if (frame_s < c.last_end_s) c.shown_until_s = frame_s + kSimultaneous_s;
  }
  std::vector<int> run_of_note;
  const std::vector<PositionRun> runs = BuildRuns(violin, notes, placed, run_of_note);
  for (Contact& c : contacts) c.run = run_of_note[c.first_note];

  Timeline timeline;
  timeline.initial_hand_x_m =
      runs.empty() ? StopDistance(violin, kFirstPositionSemitone) : runs.front().x_m;
  timeline.shifts = BuildShifts(hand, runs, options, contacts);
  timeline.fingertip_top_speed_mps = hand.fingertip_top_speed_mps;
  timeline.flight_arc_height_m = options.flight_arc_height_m;
  timeline.violin = violin;

  std::array<std::vector<Contact*>, kFingerCount> by_finger;
  for (Contact& c : contacts) by_finger[c.finger].push_back(&c);
  const double top_speed = hand.fingertip_top_speed_mps;
  const double hover = options.hover_height_m;

  // Room for the same finger to move from one stop to the next: pull, flight, push. Past the
  // notes' limit, the three are compressed in proportion.
  for (const auto& list : by_finger) {
    for (size_t i = 1; i < list.size(); ++i) {
      Contact& c1 = *list[i - 1];
      Contact& c2 = *list[i];
      const double flight_s = FlightTime(Flight(violin, c1.Hover(hover), c2, options), top_speed);
      const double needed_s = c1.pull_time_s + flight_s + c2.push_time_s;
      if (c2.onset_s - c1.end_s >= needed_s) continue;
      c1.end_s = std::min(
          c1.end_s,
          std::max(c2.onset_s - needed_s, c1.EarliestEnd(options.min_sound_fraction, c2.onset_s)));
      const double scale = std::min(1.0, (c2.onset_s - c1.end_s) / needed_s);
      c1.pull_time_s *= scale;
      c2.push_time_s *= scale;
    }
  }

  // A finger does not land where another is still down or lifting: closer to it than
  // kept_down_spacing_m per finger between them, or on its string or the next beyond it
  // along the strings (their order across the hand crossed; a finger taking over another's
  // stop). The one down leaves first, its pull
  // and its post-fly (straight up, where the other comes down) ended as the other's push
  // begins, its sound cut back within the notes' limit; past that the pull and the push are
  // compressed in proportion.
  for (size_t i = 0; i < contacts.size(); ++i) {
    Contact& next = contacts[i];
    for (size_t j = 0; j < i; ++j) {
      Contact& down = contacts[j];
      const double push_start_s = next.onset_s - next.push_time_s;
      const double leave_s = down.pull_time_s + options.post_fly_time_s;
      if (down.finger == next.finger || down.end_s + leave_s <= push_start_s ||
          next.onset_s - down.last_onset_s < kSimultaneous_s) {
        continue;
      }
      const int between = next.finger - down.finger;
      const bool neighbouring = std::abs(next.string - down.string) <= 1;
      const bool crossed = neighbouring && (between > 0 ? 1.0 : -1.0) * (next.x_m - down.x_m) < 0.0;
      if (!crossed &&
          glm::length(next.pad - down.pad) >= std::abs(between) * options.kept_down_spacing_m) {
        continue;
      }
      const double earliest_s = down.EarliestEnd(options.min_sound_fraction, next.onset_s);
      down.end_s = std::min(down.end_s, std::max(push_start_s - leave_s, earliest_s));
      const double needed_s = down.pull_time_s + next.push_time_s;
      const double scale = std::min(1.0, (next.onset_s - down.end_s) / needed_s);
      down.pull_time_s *= scale;
      next.push_time_s *= scale;
    }
  }

  for (int f = 0; f < kFingerCount; ++f) {
    std::vector<FingerSegment>& out = timeline.segments[f];
    const auto& list = by_finger[f];
    for (size_t i = 0; i < list.size(); ++i) {
      const Contact& c = *list[i];
      const glm::dvec3 above = c.Hover(hover);
      const double push_start_s = c.onset_s - c.push_time_s;
      if (i == 0) {
        const auto rest = [&](double t) {
          return IdlePoint(violin, f, c.string, timeline.HandPositionAt(t), options);
        };
        AppendFlightTo(timeline, c, -std::numeric_limits<double>::infinity(), rest, options, out);
      } else {
        const Contact& p = *list[i - 1];
        const glm::dvec3 lifted = p.Hover(hover);
        const double free_start_s = p.end_s + p.pull_time_s;
        const double post_end_s = free_start_s + options.post_fly_time_s;
        const glm::dvec3 post_end = lifted + options.post_fly_lift_m * p.normal;
        // Where the idle finger rests: its post-fly end, carried along by the hand since its
        // pad left the string (as TargetsAt carries the pull and post-fly).
        const auto carried = [&](glm::dvec3 point, double t) {
          point.x += timeline.HandPositionAt(t) - timeline.HandPositionAt(p.end_s);
          return point;
        };
        const auto rest = [&](double t) { return carried(post_end, t); };
        const double idle_flight_s =
            FlightTime(Flight(violin, rest(push_start_s), c, options), top_speed);
        if (push_start_s - free_start_s >= options.post_fly_time_s + idle_flight_s) {
          if (options.post_fly_time_s > 0.0) {
            out.push_back(
                Segment(FingerState::kPostFly, free_start_s, post_end_s, lifted, post_end, p));
          }
          AppendFlightTo(timeline, c, post_end_s, rest, options, out);
        } else {
          // No time to rest: straight from the pull into the next flight.
          AppendFlightTo(timeline, c, free_start_s, [&](double t) { return carried(lifted, t); },
                         options, out);
        }
      }
      out.push_back(Segment(FingerState::kPush, push_start_s, c.onset_s, above, c.pad, c));
      out.push_back(Segment(FingerState::kSound, c.onset_s, c.end_s, c.pad, c.pad, c));
      out.push_back(Segment(FingerState::kPull, c.end_s, c.end_s + c.pull_time_s, c.pad, above, c));
      if (i + 1 == list.size() && options.post_fly_time_s > 0.0) {
        out.push_back(Segment(FingerState::kPostFly, c.end_s + c.pull_time_s,
                              c.end_s + c.pull_time_s + options.post_fly_time_s, above,
                              above + options.post_fly_lift_m * c.normal, c));
      }
    }
    for (const FingerSegment& s : out) timeline.end_s = std::max(timeline.end_s, s.end_s);
  }
  for (size_t j = 0; j < notes.size(); ++j) {
    const double end_s = notes[j].onset_s + notes[j].duration_s;
    timeline.end_s = std::max(timeline.end_s, end_s);
    if (notes[j].finger == 0)
      timeline.open_intervals[notes[j].string].push_back({notes[j].onset_s, end_s});
  }
  return timeline;
}

double Timeline::HandPositionAt(double time_s) const {
  double x = initial_hand_x_m;
  for (const HandShift& shift : shifts) {
    if (time_s < shift.start_s) break;
    const double span = shift.end_s - shift.start_s;
    const double u = span > 0.0 ? (time_s - shift.start_s) / span : 1.0;
    x = shift.from_x_m + SmoothStep(u) * (shift.to_x_m - shift.from_x_m);
  }
  return x;
}

namespace {

// The segment of `segments` under way at `time_s`, or nullptr (idle). A segment owns
// [start, end); a later segment wins at a shared boundary.
const FingerSegment* SegmentAt(const std::vector<FingerSegment>& segments, double time_s) {
  const auto after =
      std::upper_bound(segments.begin(), segments.end(), time_s,
                       [](double t, const FingerSegment& s) { return t < s.start_s; });
  if (after == segments.begin()) return nullptr;
  const FingerSegment& s = *(after - 1);
  return time_s < s.end_s ? &s : nullptr;
}

}  // namespace

FrameTargets Timeline::TargetsAt(double time_s) const {
  FrameTargets t;
  t.time_s = time_s;
  for (int f = 0; f < kFingerCount; ++f) {
    const FingerSegment* s = SegmentAt(segments[f], time_s);
    if (s == nullptr) continue;
    t.state[f] = s->state;
    t.pad_constrained[f] = s->state == FingerState::kPush || s->state == FingerState::kSound ||
                           s->state == FingerState::kPull;
    t.target[f] = CarriedPoint(*this, f, *s, time_s);
    t.string[f] = s->string;
    t.note[f] = s->note;
  }
  t.hand_position_x_m = HandPositionAt(time_s);
  for (int string = 0; string < kStringCount; ++string) {
    // In onset order; the latest that has started is the one that can still sound.
    const auto& intervals = open_intervals[string];
    const auto after = std::upper_bound(
        intervals.begin(), intervals.end(), time_s,
        [](double t, const std::array<double, 2>& interval) { return t < interval[0]; });
    t.open_string_sounding[string] = after != intervals.begin() && time_s < (after - 1)->at(1);
  }
  return t;
}

bool Timeline::FollowFingertip(int finger, double time_s, const glm::dvec3& pad,
                               double pad_time_s) {
  if (finger < 0 || finger >= kFingerCount) {
    throw std::out_of_range("finger must be 0..3, got " + std::to_string(finger));
  }
  std::vector<FingerSegment>& list = segments[finger];
  const auto after =
      std::upper_bound(list.begin(), list.end(), time_s,
                       [](double t, const FingerSegment& s) { return t < s.start_s; });
  const bool under_way = after != list.begin() && time_s < (after - 1)->end_s;
  const auto flight = under_way ? after - 1 : after;
  if (flight == list.end() || flight->state != FingerState::kPreFly || flight->anchored) {
    return false;
  }
  // Still on the segment before the flight when the pad was seen (a pull or post-fly that a
  // low frame rate steps over): the finger has since followed the timeline's own path, and
  // the flight starts where that segment ends, as planned.
  if (flight != list.begin() && (flight - 1)->end_s > pad_time_s) return false;
  if (!under_way) {
    // Idle: does the next flight need to start now from where the fingertip really is?
    FingerSegment from_pad = *flight;
    from_pad.from = pad;
    RouteFlight(violin, flight_arc_height_m, from_pad);
    const double needed_s = PathLength(from_pad) / fingertip_top_speed_mps;
    if (std::min(flight->start_s, flight->end_s - needed_s) > time_s) return false;
  }
  flight->start_s = std::min(time_s, flight->end_s);
  flight->from = pad;
  flight->anchored = true;
  RouteFlight(violin, flight_arc_height_m, *flight);
  return true;
}

int Timeline::FrameCount(double fps) const {
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    throw std::invalid_argument("fps must be a positive finite number, got " + std::to_string(fps));
  }
  const double last = std::floor(end_s * fps + 1e-9);
  if (!(last >= 0.0 && last < std::numeric_limits<int>::max())) {
    throw std::invalid_argument("a timeline of " + std::to_string(end_s) + " s at " +
                                std::to_string(fps) + " fps has more frames than an int counts");
  }
  return static_cast<int>(last) + 1;
}

}  // namespace violinhand

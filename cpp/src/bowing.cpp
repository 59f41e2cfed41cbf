#include "violinhand/motion/bowing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace violinhand {
namespace {

// Onsets closer than this sound together, seconds (as in the timeline).
constexpr double kSimultaneous_s = 1e-9;

void RequirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("BowOptions.") + name +
                                " must be a positive finite number, got " + std::to_string(value));
  }
}

double SmoothStep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

// Tilt of the line from string k's centre to string k + 1's at x.
double PairTilt(const ViolinModel& violin, int k, double x_m) {
  const glm::dvec3 d = StringPoint(violin, k + 1, x_m) - StringPoint(violin, k, x_m);
  return std::atan2(d.z, d.y);
}

// Unit vectors of the bow frame in the violin frame for a tilt: the hair from frog to tip
// runs from the E side toward the G side; the stick lies above the hair.
glm::dvec3 HairDirection(double tilt_rad) {
  return -glm::dvec3(0.0, std::cos(tilt_rad), std::sin(tilt_rad));
}
glm::dvec3 StickDirection(double tilt_rad) {
  return glm::dvec3(0.0, -std::sin(tilt_rad), std::cos(tilt_rad));
}

// Where the hair touches the top of `strings` at x when tilted by `tilt_rad`.
glm::dvec3 ContactPoint(const ViolinModel& violin, const std::array<int, 2>& strings, double x_m,
                        double tilt_rad) {
  glm::dvec3 centre(0.0);
  double radius = 0.0;
  const int count = strings[1] < 0 ? 1 : 2;
  for (int i = 0; i < count; ++i) {
    centre += StringPoint(violin, strings[i], x_m);
    radius += 0.5 * violin.string_diameter_m[strings[i]];
  }
  return centre / double(count) + radius / double(count) * StickDirection(tilt_rad);
}

// Bow frame <- the hair touching `contact` at `position` along a hair of `hair_length_m`.
glm::dmat4 PoseThrough(const glm::dvec3& contact, double tilt_rad, double position,
                       double hair_length_m) {
  const glm::dvec3 hair = HairDirection(tilt_rad);
  const glm::dvec3 stick = StickDirection(tilt_rad);
  glm::dmat4 pose(1.0);
  pose[0] = glm::dvec4(hair, 0.0);
  pose[1] = glm::dvec4(glm::cross(stick, hair), 0.0);
  pose[2] = glm::dvec4(stick, 0.0);
  pose[3] = glm::dvec4(contact - position * hair_length_m * hair, 1.0);
  return pose;
}

// One string, or two adjacent ones, lower first.
void RequireBowable(const std::array<int, 2>& strings) {
  for (int s : strings) {
    if (s < -1 || s >= kStringCount) {
      throw std::out_of_range("bowed string must be 0..3 (or -1), got " + std::to_string(s));
    }
  }
  if (strings[0] < 0) throw std::invalid_argument("at least one string must be bowed");
  if (strings[1] >= 0 && strings[1] != strings[0] + 1) {
    throw std::invalid_argument("a bow plays two strings only if they are adjacent, got " +
                                std::to_string(strings[0]) + " and " + std::to_string(strings[1]));
  }
}

struct NoteGroup {
  int first = 0, last = 0;  // note indices
  double onset_s = 0.0, end_s = 0.0, shortest_s = 0.0;
  int slur = -1;
  std::vector<int> strings;  // ascending, distinct
};

std::vector<NoteGroup> GroupNotes(const std::vector<FingeredNote>& notes) {
  std::vector<NoteGroup> groups;
  for (size_t j = 0; j < notes.size(); ++j) {
    const FingeredNote& n = notes[j];
    if (!std::isfinite(n.onset_s) || !(n.duration_s > 0.0) || !std::isfinite(n.duration_s)) {
      throw std::invalid_argument("note " + std::to_string(j) +
                                  ": onset must be finite and duration > 0");
    }
    if (n.string < 0 || n.string >= kStringCount) {
      throw std::invalid_argument("note " + std::to_string(j) + ": string must be 0..3, got " +
                                  std::to_string(n.string));
    }
    const double end_s = n.onset_s + n.duration_s;
    if (groups.empty() || n.onset_s - groups.back().onset_s >= kSimultaneous_s) {
      if (!groups.empty() && n.onset_s < groups.back().onset_s) {
        throw std::invalid_argument("note " + std::to_string(j) + ": onsets must not decrease");
      }
      groups.push_back({int(j), int(j), n.onset_s, end_s, n.duration_s, n.slur, {}});
    }
    NoteGroup& g = groups.back();
    g.last = int(j);
    g.end_s = std::max(g.end_s, end_s);
    g.shortest_s = std::min(g.shortest_s, n.duration_s);
    g.slur = std::max(g.slur, n.slur);
    if (std::find(g.strings.begin(), g.strings.end(), n.string) == g.strings.end()) {
      g.strings.push_back(n.string);
      std::sort(g.strings.begin(), g.strings.end());
    }
  }
  return groups;
}

}  // namespace

void BowOptions::Validate() const {
  RequirePositive(bow_length_m, "bow_length_m");
  RequirePositive(hair_length_m, "hair_length_m");
  RequirePositive(bridge_distance_m, "bridge_distance_m");
  RequirePositive(max_bow_speed_mps, "max_bow_speed_mps");
  if (!(crossing_time_s >= 0.0) || !std::isfinite(crossing_time_s)) {
    throw std::invalid_argument("BowOptions.crossing_time_s must be >= 0, got " +
                                std::to_string(crossing_time_s));
  }
  if (hair_length_m >= bow_length_m) {
    throw std::invalid_argument("BowOptions.hair_length_m must be shorter than bow_length_m");
  }
}

double BowTilt(const ViolinModel& violin, const std::array<int, 2>& strings, double x_m) {
  RequireBowable(strings);
  if (strings[1] >= 0) return PairTilt(violin, strings[0], x_m);
  const int s = strings[0];
  const double pair[3] = {PairTilt(violin, 0, x_m), PairTilt(violin, 1, x_m),
                          PairTilt(violin, 2, x_m)};
  if (s == kStringG) return pair[0] - 0.5 * (pair[1] - pair[0]);
  if (s == kStringE) return pair[2] + 0.5 * (pair[2] - pair[1]);
  return 0.5 * (pair[s - 1] + pair[s]);
}

glm::dmat4 BowPose(const ViolinModel& violin, const std::array<int, 2>& strings, double x_m,
                   double tilt_rad, double position, double hair_length_m) {
  RequireBowable(strings);
  return PoseThrough(ContactPoint(violin, strings, x_m, tilt_rad), tilt_rad, position,
                     hair_length_m);
}

Bowing PlanBowing(const ViolinModel& violin, const std::vector<FingeredNote>& notes,
                  const BowOptions& options) {
  violin.Validate();
  options.Validate();
  Bowing bowing;
  bowing.crossing_time_s = options.crossing_time_s;
  bowing.hair_length_m = options.hair_length_m;
  bowing.contact_x_m = violin.string_length_m - options.bridge_distance_m;
  const std::vector<NoteGroup> groups = GroupNotes(notes);

  // Strokes: a slur's groups together, every other group alone; down and up in turn.
  double position = 0.0;
  BowDirection direction = BowDirection::kDown;
  for (size_t g = 0; g < groups.size();) {
    size_t last = g;
    while (groups[g].slur >= 0 && last + 1 < groups.size() &&
           groups[last + 1].slur == groups[g].slur) {
      ++last;
    }
    BowStroke stroke;
    stroke.start_s = groups[g].onset_s;
    stroke.end_s = groups[g].end_s;
    for (size_t k = g; k <= last; ++k) stroke.end_s = std::max(stroke.end_s, groups[k].end_s);
    stroke.first_note = groups[g].first;
    stroke.last_note = groups[last].last;
    stroke.direction = direction;
    const double share = std::min(
        1.0, options.max_bow_speed_mps * (stroke.end_s - stroke.start_s) / options.hair_length_m);
    stroke.from_position = position;
    stroke.to_position = direction == BowDirection::kDown ? std::min(1.0, position + share)
                                                          : std::max(0.0, position - share);
    position = stroke.to_position;
    direction = direction == BowDirection::kDown ? BowDirection::kUp : BowDirection::kDown;
    bowing.strokes.push_back(stroke);
    g = last + 1;
  }

  // Strings: a chord of three or four notes is bowed as two double stops, the lower pair
  // first, the upper pair from halfway through its shortest note.
  for (const NoteGroup& g : groups) {
    const auto add = [&](double time_s, int lower, int upper) {
      const std::array<int, 2> strings{lower, upper};
      bowing.string_changes.push_back(
          {time_s, strings, BowTilt(violin, strings, bowing.contact_x_m)});
    };
    const size_t n = g.strings.size();
    if (n == 1) {
      add(g.onset_s, g.strings[0], -1);
    } else {
      add(g.onset_s, g.strings[0], g.strings[1]);
      if (n > 2) add(g.onset_s + 0.5 * g.shortest_s, g.strings[n - 2], g.strings[n - 1]);
    }
  }
  return bowing;
}

BowFrame Bowing::At(const ViolinModel& violin, double time_s) const {
  BowFrame frame;
  if (strokes.empty()) {
    throw std::invalid_argument("a bowing without notes has no frames");
  }
  // The stroke under way (a later stroke wins at a shared boundary: the bow change).
  const auto after = std::upper_bound(strokes.begin(), strokes.end(), time_s,
                                      [](double t, const BowStroke& s) { return t < s.start_s; });
  if (after == strokes.begin()) {
    frame.position = strokes.front().from_position;
  } else {
    const BowStroke& s = *(after - 1);
    const double span = s.end_s - s.start_s;
    if (time_s < s.end_s) {
      const double u = (time_s - s.start_s) / span;
      frame.position = s.from_position + u * (s.to_position - s.from_position);
      frame.velocity_mps = (s.to_position - s.from_position) * hair_length_m / span;
    } else {
      frame.position = s.to_position;
    }
  }
  // The strings, and the tilt: it turns toward the next strings just before they sound.
  const auto next = std::upper_bound(string_changes.begin(), string_changes.end(), time_s,
                                     [](double t, const StringChange& c) { return t < c.time_s; });
  const StringChange& current =
      next == string_changes.begin() ? string_changes.front() : *(next - 1);
  frame.strings = current.strings;
  double tilt = current.tilt_rad;
  glm::dvec3 contact = ContactPoint(violin, current.strings, contact_x_m, current.tilt_rad);
  if (next != string_changes.end() && next != string_changes.begin()) {
    const double window = std::min(crossing_time_s, 0.5 * (next->time_s - current.time_s));
    if (window > 0.0 && time_s > next->time_s - window) {
      const double u = SmoothStep((time_s - (next->time_s - window)) / window);
      tilt += u * (next->tilt_rad - current.tilt_rad);
      contact += u * (ContactPoint(violin, next->strings, contact_x_m, next->tilt_rad) - contact);
    }
  }
  frame.pose = PoseThrough(contact, tilt, frame.position, hair_length_m);
  return frame;
}

}  // namespace violinhand

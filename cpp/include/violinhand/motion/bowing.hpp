// The bow (paper section 9): strokes from slurs, direction alternating down and up, and per
// frame the bow's place along its hair, its speed, the strings it bows and its pose.
//
// Bow frame: origin at the frog end of the hair, +X along the hair toward the tip, +Z from the
// hair toward the stick, +Y = Z x X (toward the bridge when the bow lies across the strings).
// The hair touches the string at origin + position * hair_length_m * X. Violin frame, metres,
// seconds.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <vector>

#include "violinhand/motion/timeline.hpp"
#include "violinhand/violin.hpp"

namespace violinhand {

/// Settings of the bowing. Lengths in metres, times in seconds.
struct BowOptions {
  double bow_length_m = 0.75;   ///< stick, overall (DESIGN.md: a 4/4 bow)
  double hair_length_m = 0.65;  ///< playing length of the hair
  /// The hair crosses the strings this far from the bridge (the sounding point of an
  /// ordinary mezzo-forte stroke, between the bridge and the fingerboard's end).
  double bridge_distance_m = 0.025;
  /// A stroke uses the whole hair unless that would move the bow faster than this; then the
  /// share of the hair this speed covers in the stroke's time (bow speeds of ordinary playing
  /// reach about 1 m/s: Askenfelt 1989).
  double max_bow_speed_mps = 0.8;
  /// A string crossing tilts the bow over at most this long before the new note's onset.
  double crossing_time_s = 0.04;

  /// Throws std::invalid_argument naming the first setting out of its range.
  void Validate() const;
};

enum class BowDirection : int { kDown = 0, kUp = 1 };

/// One stroke: a slur, or a note (a chord) on its own.
struct BowStroke {
  double start_s = 0.0;        ///< onset of its first note
  double end_s = 0.0;          ///< end of its last note
  double from_position = 0.0;  ///< along the hair, 0 frog .. 1 tip
  double to_position = 0.0;
  BowDirection direction = BowDirection::kDown;
  int first_note = 0;  ///< score notes first_note .. last_note
  int last_note = 0;
};

/// What the bow is doing at one moment.
struct BowFrame {
  double position = 0.0;               ///< where the hair touches the string, 0 frog .. 1 tip
  double velocity_mps = 0.0;           ///< hair speed over the string, + toward the tip (down bow)
  std::array<int, 2> strings{-1, -1};  ///< the bowed string(s), lower first, -1 padded
  glm::dmat4 pose{1.0};                ///< violin frame <- bow frame
};

/// The bowing of a whole piece.
struct Bowing {
  std::vector<BowStroke> strokes;
  /// From each time on (ascending), the bowed strings and the bow's tilt about the strings
  /// (radians, the angle of the hair's G-to-E direction above the violin's +y).
  struct StringChange {
    double time_s = 0.0;
    std::array<int, 2> strings{-1, -1};
    double tilt_rad = 0.0;
  };
  std::vector<StringChange> string_changes;
  double crossing_time_s = 0.0;
  double hair_length_m = 0.0;
  double contact_x_m = 0.0;  ///< the hair's line across the strings, distance from the nut

  /// The bow at `time_s` (before the first note: where it starts; after the last: where it
  /// stopped).
  BowFrame At(const ViolinModel& violin, double time_s) const;
};

/// Plans the strokes and string changes of `notes` (time order, as for BuildTimeline).
Bowing PlanBowing(const ViolinModel& violin, const std::vector<FingeredNote>& notes,
                  const BowOptions& options);

/// Tilt of the bow (radians, see Bowing::StringChange) that bows `strings` (one string, or
/// two adjacent ones, -1 padded) at distance `x_m` from the nut without touching the others:
/// for two strings the line through both; for one, halfway between its two neighbouring
/// pairs' lines (extrapolated at the G and E strings).
double BowTilt(const ViolinModel& violin, const std::array<int, 2>& strings, double x_m);

/// Pose (violin frame <- bow frame) of a bow with `tilt_rad` whose hair touches the top of
/// `strings` at distance `x_m` from the nut, `position` (0 frog .. 1 tip) along a hair of
/// `hair_length_m`.
glm::dmat4 BowPose(const ViolinModel& violin, const std::array<int, 2>& strings, double x_m,
                   double tilt_rad, double position, double hair_length_m);

}  // namespace violinhand

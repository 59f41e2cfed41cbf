// Geometry of a 4/4 violin: strings, stop points, fingerboard and neck surfaces, and the
// transform that places the instrument in the world in a playing pose.
//
// Violin frame (metres): origin at the nut on the fingerboard's centre line; +x along the
// strings toward the bridge, +z away from the fingerboard surface, +y across toward the E
// string. World frame: Y up, right-handed, metres; the player stands at the origin facing +Z,
// so the player's left is +X.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <glm/glm.hpp>

namespace violinhand {

/// String indices, lowest to highest.
enum StringIndex : int { kStringG = 0, kStringD = 1, kStringA = 2, kStringE = 3 };
constexpr int kStringCount = 4;

/// Where the instrument sits in the world. The violin's axes start from a base pose (strings
/// level and pointing at the player, top plate up) and are turned by `roll_rad` about the
/// strings (E side down), then `elevation_rad` (scroll up), then `yaw_rad` about world Y
/// (scroll to the player's left).
struct PlayingPose {
  glm::dvec3 nut_position_m{0.25, 1.45, 0.42};
  double yaw_rad = 0.52;        // 30 deg: scroll to the left of the player's nose
  double elevation_rad = 0.17;  // 10 deg: scroll slightly above the body
  double roll_rad = 0.61;       // 35 deg: top plate turned toward the bow arm
};

/// Dimensions of the instrument. Defaults: a 4/4 violin (string length of the Stradivari
/// 'Messiah', 328.5 mm; fingerboard and string heights from luthiers' standard set-up).
struct ViolinModel {
  double string_length_m = 0.328;  ///< vibrating length, nut to bridge
  std::array<int, kStringCount> open_pitch_midi{55, 62, 69, 76};  ///< G3 D4 A4 E5
  double string_spread_nut_m = 0.0167;     ///< G to E centre distance at the nut
  double string_spread_bridge_m = 0.034;   ///< G to E centre distance at the bridge
  double fingerboard_length_m = 0.270;
  double fingerboard_width_nut_m = 0.024;
  double fingerboard_width_end_m = 0.042;
  double fingerboard_cross_radius_m = 0.041;  ///< radius of the cross-section's arc
  double fingerboard_edge_thickness_m = 0.005;
  /// Height of each string's underside above the fingerboard, at the nut and at the
  /// fingerboard's end (G, D, A, E).
  std::array<double, kStringCount> string_height_nut_m{0.0005, 0.0005, 0.0005, 0.0005};
  std::array<double, kStringCount> string_height_end_m{0.0055, 0.0048, 0.0042, 0.0035};
  std::array<double, kStringCount> string_diameter_m{0.00085, 0.00068, 0.00055, 0.00045};
  double neck_length_m = 0.130;       ///< nut to the neck's heel, where the body begins
  double neck_depth_nut_m = 0.020;    ///< below the fingerboard's edge, at the nut
  double neck_depth_heel_m = 0.024;   ///< the same at the heel
  /// Stops closer than this to the fingerboard's end are not playable.
  double fingerboard_end_margin_m = 0.010;
  PlayingPose pose;

  /// Throws std::invalid_argument naming the first field that is not physical.
  void Validate() const;
};

/// A stop of one string at one semitone count, violin frame.
struct StopPoint {
  int string = 0;
  int semitones = 0;
  double x_m = 0.0;               ///< distance from the nut along the fingerboard axis
  glm::dvec3 fingerboard_point;   ///< where the pressed string meets the fingerboard
  glm::dvec3 pad_target;          ///< top of the pressed string: where the finger pad rests
  glm::dvec3 resting_point;       ///< the string's centre above that point when not pressed
  glm::dvec3 surface_normal;      ///< fingerboard normal there (unit, away from the wood)
};

/// A way to sound a pitch: on `string`, `semitones` above its open pitch.
struct StringPlacement {
  int string = 0;
  int semitones = 0;
};

/// x of the stop `semitones` above the open string: L (1 - 2^(-n/12)).
double StopDistance(const ViolinModel& violin, double semitones);

/// Inverse of StopDistance: semitones (fractional) of the stop at `x_m`; std::invalid_argument
/// unless x_m < string_length_m (the bridge is infinitely many semitones up).
double SemitonesAt(const ViolinModel& violin, double x_m);

/// Highest semitone count that still lies on the fingerboard (with its end margin).
int HighestSemitone(const ViolinModel& violin);

/// Stop point of `string` at `semitones` (0 = open: the point at the nut). Throws
/// std::out_of_range for a string outside 0..3 or semitones outside 0..HighestSemitone.
StopPoint StopPointOf(const ViolinModel& violin, int string, int semitones);

/// Every (string, semitones) that sounds `pitch_midi`, lowest string first; empty when no
/// string can (below G3, or above the fingerboard's end).
std::vector<StringPlacement> PlacementsOf(const ViolinModel& violin, int pitch_midi);

/// Centre of the unpressed string at distance `x_m` from the nut (valid from the nut to the
/// bridge), violin frame.
glm::dvec3 StringPoint(const ViolinModel& violin, int string, double x_m);

/// Unit direction of the string from the nut toward the bridge.
glm::dvec3 StringDirection(const ViolinModel& violin, int string);

/// Lateral position y of the string's centre line at x (linear between nut and bridge).
double StringLateral(const ViolinModel& violin, int string, double x_m);

/// Fingerboard width at x (linear from nut to end).
double FingerboardWidth(const ViolinModel& violin, double x_m);

/// Height z of the fingerboard's top surface at (x, y); the surface is a cylinder of the
/// cross radius whose crown is at z = 0.
double FingerboardSurfaceHeight(const ViolinModel& violin, double y_m);

/// Unit normal of the fingerboard surface at lateral position y.
glm::dvec3 FingerboardNormal(const ViolinModel& violin, double y_m);

/// Signed distance (metres) from `point` to the solid made of fingerboard and neck:
/// negative inside, positive outside. Exact for the fingerboard's top arc, an
/// approximation (half-ellipse) for the neck; points beyond the fingerboard's end measure
/// to its end face.
double SignedDistanceToInstrument(const ViolinModel& violin, const glm::dvec3& point);

/// A lower bound on SignedDistanceToInstrument that costs a few comparisons and no square
/// root, for callers that only need to know whether a point keeps some clearance: the
/// height above the fingerboard's crown, the lateral distance beyond the widest half-width
/// (scaled where the neck's half-ellipse is shallower than it is wide) and the distances
/// before the nut and beyond the fingerboard's end.
class InstrumentDistanceBound {
 public:
  explicit InstrumentDistanceBound(const ViolinModel& violin);
  /// At most SignedDistanceToInstrument(violin, point) as computed, rounding included, for
  /// every point (violin frame, metres); often far below it, never above. Inline: the wrist
  /// objective G asks it of every joint and fingertip at every evaluation.
  double operator()(const glm::dvec3& p) const {
    // SignedDistanceToInstrument is max(min(fingerboard, neck), -x, x - fingerboard length);
    // a lower bound on both of fingerboard and neck bounds their minimum.
    double bound = std::max(-p.x, p.x - fingerboard_length_m_);
    // Above the crown's circle's lowest point the arc's term is at least z, and the neck's
    // cut (z - underside - edge thickness) is z minus the surface height at the edge, <= 0.
    if (p.z >= -cross_radius_m_) bound = std::max(bound, p.z);
    // Beside the fingerboard: its slab's term |y| - w/2, and the neck's half-ellipse
    // (|y| / (w/2) - 1) min(w/2, depth), are both at least (|y| - widest) times the factor.
    const double lateral = std::abs(p.y) - widest_half_width_m_;
    if (lateral >= 0.0 && p.x <= string_length_m_) {
      bound = std::max(bound, lateral * lateral_factor_);
    }
    return bound - kBoundMargin_m;
  }

 private:
  /// What the bound keeps below the distance: a nanometre, far above the rounding of the
  /// distance's terms (about 1e-17 m at these sizes) and far below any clearance.
  static constexpr double kBoundMargin_m = 1e-9;
  double cross_radius_m_ = 0.0;
  double fingerboard_length_m_ = 0.0;
  double string_length_m_ = 0.0;     // the lateral bound holds for x up to the bridge
  double widest_half_width_m_ = 0.0;  // over x in [0, string length]
  double lateral_factor_ = 0.0;       // min(1, shallowest neck depth / widest half-width)
};

/// Height of `point` above the centre of `string` (positive above the string, along the
/// fingerboard normal there).
double HeightAboveString(const ViolinModel& violin, int string, const glm::dvec3& point);

/// A point on the neck's surface at distance x from the nut; `angle_rad` runs around the
/// neck's half-elliptic cross-section from the G-side edge (0) through the bottom (pi/2) to
/// the E-side edge (pi).
glm::dvec3 NeckSurfacePoint(const ViolinModel& violin, double x_m, double angle_rad);

/// Rigid transform from the violin frame to the world frame for the model's playing pose.
glm::dmat4 ViolinToWorld(const ViolinModel& violin);

}  // namespace violinhand

#include "violinhand/violin.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

namespace violinhand {
namespace {

void RequirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("ViolinModel.") + name + " must be a positive finite " +
                                "length in metres, got " + std::to_string(value));
  }
}

void RequireString(int string) {
  if (string < 0 || string >= kStringCount) {
    throw std::out_of_range("string must be 0 (G) .. 3 (E), got " + std::to_string(string));
  }
}

// Lateral offset of a string from the centre line as a share of the G-to-E spread.
double StringShare(int string) { return (string - 1.5) / 3.0; }

double NeckDepth(const ViolinModel& v, double x_m) {
  const double t = std::clamp(x_m / v.neck_length_m, 0.0, 1.0);
  return v.neck_depth_nut_m + t * (v.neck_depth_heel_m - v.neck_depth_nut_m);
}

// z of the fingerboard's underside, where the neck begins, at lateral edge y = w/2.
double FingerboardUnderside(const ViolinModel& v, double x_m) {
  return FingerboardSurfaceHeight(v, 0.5 * FingerboardWidth(v, x_m)) -
         v.fingerboard_edge_thickness_m;
}

}  // namespace

void ViolinModel::Validate() const {
  RequirePositive(string_length_m, "string_length_m");
  RequirePositive(string_spread_nut_m, "string_spread_nut_m");
  RequirePositive(string_spread_bridge_m, "string_spread_bridge_m");
  RequirePositive(fingerboard_length_m, "fingerboard_length_m");
  RequirePositive(fingerboard_width_nut_m, "fingerboard_width_nut_m");
  RequirePositive(fingerboard_width_end_m, "fingerboard_width_end_m");
  RequirePositive(fingerboard_cross_radius_m, "fingerboard_cross_radius_m");
  RequirePositive(fingerboard_edge_thickness_m, "fingerboard_edge_thickness_m");
  RequirePositive(neck_length_m, "neck_length_m");
  RequirePositive(neck_depth_nut_m, "neck_depth_nut_m");
  RequirePositive(neck_depth_heel_m, "neck_depth_heel_m");
  for (int s = 0; s < kStringCount; ++s) {
    RequirePositive(string_height_nut_m[s], "string_height_nut_m");
    RequirePositive(string_height_end_m[s], "string_height_end_m");
    RequirePositive(string_diameter_m[s], "string_diameter_m");
    if (s > 0 && open_pitch_midi[s] <= open_pitch_midi[s - 1]) {
      throw std::invalid_argument("ViolinModel.open_pitch_midi must rise from G to E, got " +
                                  std::to_string(open_pitch_midi[s - 1]) + " then " +
                                  std::to_string(open_pitch_midi[s]));
    }
  }
  if (fingerboard_length_m >= string_length_m) {
    throw std::invalid_argument("ViolinModel.fingerboard_length_m must be shorter than the string");
  }
  if (0.5 * fingerboard_width_end_m >= fingerboard_cross_radius_m) {
    throw std::invalid_argument(
        "ViolinModel.fingerboard_cross_radius_m must exceed half the fingerboard's width");
  }
  if (!(fingerboard_end_margin_m >= 0.0) || fingerboard_end_margin_m >= fingerboard_length_m) {
    throw std::invalid_argument("ViolinModel.fingerboard_end_margin_m must lie in [0, length)");
  }
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(pose.nut_position_m[c])) {
      throw std::invalid_argument("ViolinModel.pose.nut_position_m must be finite");
    }
  }
  if (!std::isfinite(pose.yaw_rad) || !std::isfinite(pose.elevation_rad) ||
      !std::isfinite(pose.roll_rad)) {
    throw std::invalid_argument("ViolinModel.pose angles (yaw, elevation, roll) must be finite");
  }
}

double StopDistance(const ViolinModel& violin, double semitones) {
  return violin.string_length_m * (1.0 - std::exp2(-semitones / 12.0));
}

double SemitonesAt(const ViolinModel& violin, double x_m) {
  if (!(x_m < violin.string_length_m)) {  // NaN too
    throw std::invalid_argument("x_m must lie before the bridge (< " +
                                std::to_string(violin.string_length_m) + " m), got " +
                                std::to_string(x_m));
  }
  return -12.0 * std::log2(1.0 - x_m / violin.string_length_m);
}

int HighestSemitone(const ViolinModel& violin) {
  const double x_max = violin.fingerboard_length_m - violin.fingerboard_end_margin_m;
  return static_cast<int>(std::floor(SemitonesAt(violin, x_max)));
}

double StringLateral(const ViolinModel& violin, int string, double x_m) {
  RequireString(string);
  const double t = x_m / violin.string_length_m;
  const double spread =
      violin.string_spread_nut_m + t * (violin.string_spread_bridge_m - violin.string_spread_nut_m);
  return StringShare(string) * spread;
}

double FingerboardWidth(const ViolinModel& violin, double x_m) {
  const double t = x_m / violin.fingerboard_length_m;
  return violin.fingerboard_width_nut_m +
         t * (violin.fingerboard_width_end_m - violin.fingerboard_width_nut_m);
}

double FingerboardSurfaceHeight(const ViolinModel& violin, double y_m) {
  const double r = violin.fingerboard_cross_radius_m;
  const double y = std::min(std::abs(y_m), r);
  return std::sqrt(r * r - y * y) - r;
}

glm::dvec3 FingerboardNormal(const ViolinModel& violin, double y_m) {
  const double r = violin.fingerboard_cross_radius_m;
  const double y = std::clamp(y_m, -r, r);
  return glm::dvec3(0.0, y / r, std::sqrt(r * r - y * y) / r);
}

glm::dvec3 StringPoint(const ViolinModel& violin, int string, double x_m) {
  RequireString(string);
  // The string is straight: through its centre above the nut and above the fingerboard's end.
  const double x_end = violin.fingerboard_length_m;
  const double radius = 0.5 * violin.string_diameter_m[string];
  const auto centre_at = [&](double x, double height) {
    const double y = StringLateral(violin, string, x);
    return glm::dvec3(x, y, 0.0) +
           glm::dvec3(0.0, 0.0, FingerboardSurfaceHeight(violin, y)) +
           (height + radius) * FingerboardNormal(violin, y);
  };
  const glm::dvec3 at_nut = centre_at(0.0, violin.string_height_nut_m[string]);
  const glm::dvec3 at_end = centre_at(x_end, violin.string_height_end_m[string]);
  const double t = (x_m - at_nut.x) / (at_end.x - at_nut.x);
  return at_nut + t * (at_end - at_nut);
}

glm::dvec3 StringDirection(const ViolinModel& violin, int string) {
  return glm::normalize(StringPoint(violin, string, violin.fingerboard_length_m) -
                        StringPoint(violin, string, 0.0));
}

StopPoint StopPointOf(const ViolinModel& violin, int string, int semitones) {
  RequireString(string);
  const int highest = HighestSemitone(violin);
  if (semitones < 0 || semitones > highest) {
    throw std::out_of_range("semitones must be 0 .. " + std::to_string(highest) +
                            " on this fingerboard, got " + std::to_string(semitones));
  }
  StopPoint stop;
  stop.string = string;
  stop.semitones = semitones;
  stop.x_m = StopDistance(violin, semitones);
  const double y = StringLateral(violin, string, stop.x_m);
  stop.surface_normal = FingerboardNormal(violin, y);
  stop.fingerboard_point = glm::dvec3(stop.x_m, y, FingerboardSurfaceHeight(violin, y));
  stop.pad_target = stop.fingerboard_point + violin.string_diameter_m[string] * stop.surface_normal;
  stop.resting_point = StringPoint(violin, string, stop.x_m);
  return stop;
}

std::vector<StringPlacement> PlacementsOf(const ViolinModel& violin, int pitch_midi) {
  std::vector<StringPlacement> placements;
  const int highest = HighestSemitone(violin);
  for (int s = 0; s < kStringCount; ++s) {
    const int n = pitch_midi - violin.open_pitch_midi[s];
    if (n >= 0 && n <= highest) placements.push_back({s, n});
  }
  return placements;
}

double HeightAboveString(const ViolinModel& violin, int string, const glm::dvec3& point) {
  const glm::dvec3 centre = StringPoint(violin, string, point.x);
  const glm::dvec3 normal = FingerboardNormal(violin, centre.y);
  return glm::dot(point - centre, normal) - 0.5 * violin.string_diameter_m[string];
}

glm::dvec3 NeckSurfacePoint(const ViolinModel& violin, double x_m, double angle_rad) {
  const double half_width = 0.5 * FingerboardWidth(violin, x_m);
  const double top = FingerboardUnderside(violin, x_m);
  return glm::dvec3(x_m, -half_width * std::cos(angle_rad),
                    top - NeckDepth(violin, x_m) * std::sin(angle_rad));
}

double SignedDistanceToInstrument(const ViolinModel& violin, const glm::dvec3& p) {
  const double r = violin.fingerboard_cross_radius_m;
  const double half_width = 0.5 * FingerboardWidth(violin, std::max(p.x, 0.0));
  const double underside = FingerboardUnderside(violin, std::max(p.x, 0.0));
  // Fingerboard: the intersection of the cylinder under its arc, the slab between its edges
  // and the half-space above its underside.
  // Square roots of sums of squares rather than std::hypot: the coordinates are centimetres,
  // far from overflow, and hypot's care for it costs a tenth of the wrist objective G.
  const double arc = std::sqrt(p.y * p.y + (p.z + r) * (p.z + r)) - r;
  const double fingerboard =
      std::max({arc, std::abs(p.y) - half_width, underside - p.z});
  // Neck: a half-ellipse hanging below the fingerboard, as far as the heel. Its top is cut
  // one edge thickness above the fingerboard's underside, inside the fingerboard, so that the
  // two solids overlap: were they only to touch, the union's distance would read 0 instead
  // of negative on the shared face, a seam inside the wood.
  const double depth = NeckDepth(violin, p.x);
  const double ey = p.y / half_width, ez = (p.z - underside) / depth;
  const double ellipse = (std::sqrt(ey * ey + ez * ez) - 1.0) * std::min(half_width, depth);
  double neck = std::max(ellipse, p.z - underside - violin.fingerboard_edge_thickness_m);
  neck = std::max(neck, p.x - violin.neck_length_m);
  double distance = std::min(fingerboard, neck);
  distance = std::max(distance, -p.x);  // nothing of the model lies before the nut
  distance = std::max(distance, p.x - violin.fingerboard_length_m);
  return distance;
}

InstrumentDistanceBound::InstrumentDistanceBound(const ViolinModel& violin)
    : cross_radius_m_(violin.fingerboard_cross_radius_m),
      fingerboard_length_m_(violin.fingerboard_length_m),
      string_length_m_(violin.string_length_m),
      widest_half_width_m_(0.5 * std::max(FingerboardWidth(violin, 0.0),
                                          FingerboardWidth(violin, violin.string_length_m))) {
  const double shallowest = std::min(violin.neck_depth_nut_m, violin.neck_depth_heel_m);
  lateral_factor_ = std::min(1.0, shallowest / widest_half_width_m_);
}

glm::dmat4 ViolinToWorld(const ViolinModel& violin) {
  const PlayingPose& pose = violin.pose;
  // Base pose: strings along world -Z (toward the player), top plate up (+Y), so +y (E side)
  // points to the player's right (-X).
  glm::dmat4 base(1.0);
  base[0] = glm::dvec4(0.0, 0.0, -1.0, 0.0);
  base[1] = glm::dvec4(-1.0, 0.0, 0.0, 0.0);
  base[2] = glm::dvec4(0.0, 1.0, 0.0, 0.0);
  const glm::dmat4 roll = glm::rotate(glm::dmat4(1.0), -pose.roll_rad, glm::dvec3(1, 0, 0));
  const glm::dmat4 elevation =
      glm::rotate(glm::dmat4(1.0), -pose.elevation_rad, glm::dvec3(1, 0, 0));
  const glm::dmat4 yaw = glm::rotate(glm::dmat4(1.0), pose.yaw_rad, glm::dvec3(0, 1, 0));
  const glm::dmat4 place = glm::translate(glm::dmat4(1.0), pose.nut_position_m);
  return place * yaw * elevation * base * roll;
}

}  // namespace violinhand

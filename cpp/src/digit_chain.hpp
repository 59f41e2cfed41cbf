// The pad point of one digit in its base frame, written once for any scalar type so that the
// same chain serves forward kinematics (double) and the IK Jacobian (ceres::Jet).
#pragma once

#include <cmath>

#include "violinhand/hand.hpp"

namespace violinhand::internal {

/// Pad point of `digit` in its base frame for free angles (flexion 1, abduction 1, flexion 2).
/// The three flexions share one axis after abduction, so the chain is planar in the abducted
/// plane: u along the digit, w dorsal.
template <typename T>
void DigitPadPoint(const DigitModel& digit, const T& flexion1, const T& abduction1,
                   const T& flexion2, T pad[3]) {
  using std::cos;
  using std::sin;
  const T phi1 = flexion1;
  const T phi2 = flexion1 + flexion2;
  const T phi3 = phi2 + digit.flexion3_ratio * flexion2;
  const double l1 = digit.segment_length_m[0];
  const double l2 = digit.segment_length_m[1];
  const double l3 = digit.segment_length_m[2];
  const double r = digit.pad_radius_m;
  const T pad_direction = digit.pad_angle_rad - phi3;
  const T u = l1 * cos(phi1) + l2 * cos(phi2) + l3 * cos(phi3) + r * sin(pad_direction);
  const T w = -(l1 * sin(phi1) + l2 * sin(phi2) + l3 * sin(phi3)) - r * cos(pad_direction);
  pad[0] = u * cos(abduction1);
  pad[1] = u * sin(abduction1);
  pad[2] = w;
}

}  // namespace violinhand::internal

// One digit's kinematic chain, written once for any scalar type: forward kinematics
// evaluates it on doubles, the IK Jacobian on ceres::Jet.
//
// After the abduction every flexion axis is the same (the abducted +Y), so the chain is planar
// in the abducted plane: joint frame k (k = 0, 1, 2) of a digit is, in its base frame,
// Rz(abduction) Ry(phi_k) with phi_k the sum of the flexions up to joint k, and every point of
// the digit has in-plane coordinates u (along the abducted +X) and w (dorsal, +Z); in the base
// frame it is (u cos(abduction), u sin(abduction), w). Ry(phi) turns +X to (cos phi, 0,
// -sin phi): flexion curls the digit toward the palm.
#pragma once

#include <cmath>

#include "violinhand/hand.hpp"

namespace violinhand::internal {

/// A digit's chain in the abducted plane, for one set of joint angles.
template <typename T>
struct PlanarDigit {
  T cos_abduction, sin_abduction;
  /// cos and sin of phi_k, the cumulative flexion of joint frame k.
  T cos_phi[3], sin_phi[3];
  /// In-plane origins of joint frames 1 and 2, then of the distal bone's end (u, w); joint
  /// frame 0 sits at the base's origin.
  T u[3], w[3];
  /// Pad point and the pad's outward unit normal, in-plane.
  T pad_u, pad_w, normal_u, normal_w;
  /// sin and cos of the pad angle: the pad's direction (sin, 0, -cos) in the distal frame.
  double sin_pad, cos_pad;
};

/// Evaluates the chain for the four stored angles (flexion 1, abduction 1, flexion 2,
/// flexion 3), radians.
template <typename T>
void EvaluatePlanarDigit(const DigitModel& digit, const T& flexion1, const T& abduction1,
                         const T& flexion2, const T& flexion3, PlanarDigit<T>& c) {
  using std::cos;
  using std::sin;
  // Inputs and constants in locals first: stores into `c` could alias them, and a reload
  // between sin(x) and cos(x) keeps the compiler from fusing the two into one sincos.
  const T abduction = abduction1;
  const T phi[3] = {flexion1, flexion1 + flexion2, flexion1 + flexion2 + flexion3};
  const double length[3] = {digit.segment_length_m[0], digit.segment_length_m[1],
                            digit.segment_length_m[2]};
  const double pad_angle = digit.pad_angle_rad;
  const double pad_radius = digit.pad_radius_m;
  c.cos_abduction = cos(abduction);
  c.sin_abduction = sin(abduction);
  T u(0.0), w(0.0);
  for (int k = 0; k < 3; ++k) {
    c.cos_phi[k] = cos(phi[k]);
    c.sin_phi[k] = sin(phi[k]);
    u += length[k] * c.cos_phi[k];
    w -= length[k] * c.sin_phi[k];
    c.u[k] = u;
    c.w[k] = w;
  }
  // The pad direction (sin p, 0, -cos p) of the distal frame, p = pad_angle_rad, turned by
  // Ry(phi_2): in-plane (sin(p - phi_2), -cos(p - phi_2)).
  c.sin_pad = std::sin(pad_angle);
  c.cos_pad = std::cos(pad_angle);
  c.normal_u = c.sin_pad * c.cos_phi[2] - c.cos_pad * c.sin_phi[2];
  c.normal_w = -(c.cos_pad * c.cos_phi[2] + c.sin_pad * c.sin_phi[2]);
  c.pad_u = u + pad_radius * c.normal_u;
  c.pad_w = w + pad_radius * c.normal_w;
}

/// Pad point of `digit` in its base frame for free angles (flexion 1, abduction 1, flexion 2),
/// flexion 3 coupled to flexion 2. Metres.
template <typename T>
void DigitPadPoint(const DigitModel& digit, const T& flexion1, const T& abduction1,
                   const T& flexion2, T pad[3]) {
  PlanarDigit<T> c;
  EvaluatePlanarDigit(digit, flexion1, abduction1, flexion2, digit.flexion3_ratio * flexion2, c);
  pad[0] = c.pad_u * c.cos_abduction;
  pad[1] = c.pad_u * c.sin_abduction;
  pad[2] = c.pad_w;
}

}  // namespace violinhand::internal

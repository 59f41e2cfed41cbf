// One digit's kinematic chain, written once for any scalar type: forward kinematics
// evaluates it on doubles, the IK Jacobian on ceres::Jet.
//
// After the abduction every flexion axis is the same (the abducted +Y), so the chain is planar
// in the abducted plane: joint frame k (k = 0, 1, 2) of a digit is, in its base frame,
// Rz(abduction) Ry(phi_k) with phi_k the sum of the flexions up to joint k, and every point of
// the digit has in-plane coordinates u (along the abducted +X) and w (dorsal, +Z); in the base
// frame it is (u cos(abduction), u sin(abduction), w). Ry(phi) turns +X to (cos phi, 0,
// -sin phi): flexion curls the digit toward the palm.
//
// The chain is split in two so that whole-hand forward kinematics can take the cosines and
// sines of all digits in one vectorised pass: ChainAngles gives the angles, EvaluatePlanarDigit
// the rest from their cosines and sines.
#pragma once

#include <cmath>

#include "violinhand/hand.hpp"
#include "violinhand/ik.hpp"

namespace violinhand::internal {

/// The angles of one digit's chain: the abduction, the cumulative flexions phi_0..2, and the
/// pad normal's in-plane angle.
enum ChainAngle { kAbduction, kPhi0, kPhi1, kPhi2, kPadNormal, kChainAngleCount };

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
};

/// The chain's angles for the four stored joint angles (flexion 1, abduction 1, flexion 2,
/// flexion 3), radians. The pad direction (sin p, 0, -cos p) of the distal frame, p =
/// pad_angle_rad, turned by Ry(phi_2) is in-plane (sin(p - phi_2), -cos(p - phi_2)).
template <typename T>
void ChainAngles(const DigitModel& digit, const T& flexion1, const T& abduction1, const T& flexion2,
                 const T& flexion3, T angles[kChainAngleCount]) {
  angles[kAbduction] = abduction1;
  angles[kPhi0] = flexion1;
  angles[kPhi1] = flexion1 + flexion2;
  angles[kPhi2] = angles[kPhi1] + flexion3;
  angles[kPadNormal] = digit.pad_angle_rad - angles[kPhi2];
}

/// Evaluates the chain from the cosines and sines of its ChainAngles.
template <typename T>
void EvaluatePlanarDigit(const DigitModel& digit, const T cosines[kChainAngleCount],
                         const T sines[kChainAngleCount], PlanarDigit<T>& c) {
  c.cos_abduction = cosines[kAbduction];
  c.sin_abduction = sines[kAbduction];
  T u(0.0), w(0.0);
  for (int k = 0; k < 3; ++k) {
    c.cos_phi[k] = cosines[kPhi0 + k];
    c.sin_phi[k] = sines[kPhi0 + k];
    u += digit.segment_length_m[k] * c.cos_phi[k];
    w -= digit.segment_length_m[k] * c.sin_phi[k];
    c.u[k] = u;
    c.w[k] = w;
  }
  c.normal_u = sines[kPadNormal];
  c.normal_w = -cosines[kPadNormal];
  c.pad_u = u + digit.pad_radius_m * c.normal_u;
  c.pad_w = w + digit.pad_radius_m * c.normal_w;
}

/// Evaluates the chain for the four stored joint angles (flexion 1, abduction 1, flexion 2,
/// flexion 3), radians.
template <typename T>
void EvaluatePlanarDigit(const DigitModel& digit, const T& flexion1, const T& abduction1,
                         const T& flexion2, const T& flexion3, PlanarDigit<T>& c) {
  using std::cos;
  using std::sin;
  T angles[kChainAngleCount], cosines[kChainAngleCount], sines[kChainAngleCount];
  ChainAngles(digit, flexion1, abduction1, flexion2, flexion3, angles);
  for (int k = 0; k < kChainAngleCount; ++k) {
    cosines[k] = cos(angles[k]);
    sines[k] = sin(angles[k]);
  }
  EvaluatePlanarDigit(digit, cosines, sines, c);
}

/// SolveDigitIkInBase from a prepared start that also gives, when the solve moved from the
/// start, the cosines and sines of the solution's ChainAngles (kChainAngleCount each, into
/// `cosines` and `sines` if not null): the values the forward kinematics would work out for
/// those angles, which the solve worked out at its last step. Left as they were when no step
/// was taken (the solution is the start).
IkSummary SolveDigitIkInBase(const DigitModel& digit, const glm::dvec3& target_in_base,
                             const IkOptions& options, const IkStart& start,
                             std::array<double, 3>& free_angles, double* cosines, double* sines);

/// TargetInDigitBase from the inverses of the wrist's orientation and of the digit's base
/// orientation (glm::inverse of each), for callers that keep them.
glm::dvec3 TargetInDigitBase(const glm::dquat& hand_from_violin, const glm::dvec3& wrist_position,
                             const glm::dquat& base_from_hand, const glm::dvec3& base_position,
                             const glm::dvec3& target);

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

// Cosines and sines of many angles in one vectorised pass, for the forward kinematics that
// every IK step, wrist evaluation and passive-finger update calls: libm's sincos takes one
// angle at a time and was half of the whole hand's forward kinematics.
#pragma once

namespace violinhand::internal {

/// cosines[i] = cos(angles[i]) and sines[i] = sin(angles[i]) for i < n, within 2^-51 of the
/// exact values for |angle| <= kSinCosReducedLimit; any larger or non-finite angle sends the
/// whole call to std::cos and std::sin.
void SinCosMany(int n, const double* angles, double* cosines, double* sines);

/// Largest |angle| (radians) reduced by the two-part pi/2 of SinCosMany.
inline constexpr double kSinCosReducedLimit = 1.0e6;

}  // namespace violinhand::internal

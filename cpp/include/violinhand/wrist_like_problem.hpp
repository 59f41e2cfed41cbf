// A stand-in for the wrist objective G (issue 3; Kim et al. 2000, section 5) with its shape,
// scales and kinks, so that the minimiser can be benchmarked and held against other
// minimisers before the motion module provides G. It is not a hand model.
//
// State x, (6,): wrist position (m, violin frame) then the hand's rotation vector (rad,
// axis times angle, hand frame to violin frame). The terms, each a squared quantity over
// its scale:
//   reach      two fingers whose knuckles (fixed in the hand) must lie at their reach from
//              the fingertip targets on the strings;
//   movement   wrist position and rotation since the previous frame (paper: "remain in the
//              same position");
//   cone       max(0, cos(limit) - n.z')^2: the hand's pad direction n within a cone
//              around the fingerboard's inward normal z' (paper: sound quality);
//   clearance  max(0, height - z_palm)^2: a palm point kept above a height (paper:
//              collision avoidance).
// Frame 0's optimum is the rest state, where every term is 0 (the clearance exactly at its
// kink); later frames move the two targets back and forth along and across the strings.
// The numbers below are chosen to give G's scales (centimetres and tenths of a radian of
// movement per frame, millimetre tolerances on reach and clearance), not measured.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

namespace violinhand {

class WristLikeProblem {
 public:
  static constexpr int kSize = 6;
  using State = Eigen::Matrix<double, kSize, 1>;

  /// The problem of frame `frame` (>= 0) at `frames_per_second` (0, 1000], whose movement
  /// term is measured from `previous_state` (the previous frame's solution; RestState() for
  /// frame 1). std::invalid_argument otherwise.
  WristLikeProblem(int frame, const State& previous_state, double frames_per_second = 60.0);

  /// Frame 0's optimum: wrist 7 cm above the fingerboard, hand turned by about 20 degrees.
  static State RestState();
  /// Typical size of each coordinate for PowellOptions::scale: 1 cm, 0.1 rad.
  static State Scale();

  template <typename T>
  T operator()(const T* x) const;

  double operator()(const Eigen::VectorXd& x) const { return (*this)(x.data()); }

 private:
  State previous_state_;
  std::array<Eigen::Vector3d, 2> target_m_;  ///< fingertip targets this frame, violin frame
  double clearance_m_;                       ///< lowest allowed palm height: its rest height
  double cone_cos_;                          ///< cos of the cone's half angle
};

namespace wrist_like {

// Hand geometry, hand frame, metres: knuckles of the two playing fingers and a palm point.
inline const std::array<Eigen::Vector3d, 2> kKnuckleM = {Eigen::Vector3d(-0.010, 0.020, -0.030),
                                                         Eigen::Vector3d(0.015, 0.025, -0.030)};
inline const std::array<double, 2> kReachM = {0.055, 0.060};  // knuckle to pad, curved finger
inline const Eigen::Vector3d kPalmM(0.0, 0.0, -0.040);
inline const Eigen::Vector3d kPadDirection(0.0, 0.0, -1.0);  // hand frame, toward the strings
// Direction from each knuckle to its target at rest, violin frame (normalised on use).
inline const std::array<Eigen::Vector3d, 2> kRestReachDirection = {Eigen::Vector3d(0.2, 0.3, -1.0),
                                                                   Eigen::Vector3d(0.1, 0.2, -1.0)};
// Targets oscillate about their rest points, along (x) and across (y) the strings:
// amplitude (m) and period (s). Peak speeds about 6 cm/s, 1 mm per frame at 60 fps.
inline const std::array<Eigen::Vector3d, 2> kTargetAmplitudeM = {
    Eigen::Vector3d(0.020, 0.004, 0.0), Eigen::Vector3d(0.018, -0.006, 0.0)};
inline const std::array<double, 2> kTargetPeriodS = {2.0, 1.5};
constexpr double kConeHalfAngleRad = 0.436;  // 25 degrees
constexpr double kReachScaleM = 0.002;
constexpr double kMoveScaleM = 0.010;
constexpr double kTurnScaleRad = 0.100;
constexpr double kConeScale = 0.050;
constexpr double kClearanceScaleM = 0.002;

// Rotation matrix (row-major 3x3) of the rotation vector r: Rodrigues' formula, to first
// order below 1e-8 rad where the exact one divides by zero.
template <typename T>
void RotationMatrix(const T* r, T* m) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  T c(1), s(1), k(0);  // R = c I + s [r]x + k r r^T
  if (!(theta2 < T(1e-16))) {
    const T theta = sqrt(theta2);
    c = cos(theta);
    s = sin(theta) / theta;
    k = (T(1) - c) / theta2;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[3 * i + j] = k * r[i] * r[j] + (i == j ? c : T(0));
  }
  m[1] -= s * r[2], m[2] += s * r[1];
  m[3] += s * r[2], m[5] -= s * r[0];
  m[6] -= s * r[1], m[7] += s * r[0];
}

template <typename T>
void Apply(const T* m, const Eigen::Vector3d& v, T* out) {
  for (int i = 0; i < 3; ++i) out[i] = m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2];
}

}  // namespace wrist_like

template <typename T>
T WristLikeProblem::operator()(const T* x) const {
  using std::sqrt;
  namespace w = wrist_like;
  const T* position = x;
  const T* rotation = x + 3;
  T rotation_matrix[9];
  w::RotationMatrix(rotation, rotation_matrix);
  T cost(0);
  for (int k = 0; k < 2; ++k) {
    T knuckle[3];
    w::Apply(rotation_matrix, w::kKnuckleM[k], knuckle);
    T distance2(0);
    for (int i = 0; i < 3; ++i) {
      const T d = position[i] + knuckle[i] - target_m_[k][i];
      distance2 += d * d;
    }
    const T reach_error = (sqrt(distance2) - w::kReachM[k]) / w::kReachScaleM;
    cost += reach_error * reach_error;
  }
  for (int i = 0; i < 3; ++i) {
    const T move = (position[i] - previous_state_[i]) / w::kMoveScaleM;
    const T turn = (rotation[i] - previous_state_[3 + i]) / w::kTurnScaleRad;
    cost += move * move + turn * turn;
  }
  T pad[3];
  w::Apply(rotation_matrix, w::kPadDirection, pad);
  const T cone_violation = (cone_cos_ + pad[2]) / w::kConeScale;  // n.z' = -pad_z
  if (cone_violation > T(0)) cost += cone_violation * cone_violation;
  T palm[3];
  w::Apply(rotation_matrix, w::kPalmM, palm);
  const T clearance_violation = (clearance_m_ - (position[2] + palm[2])) / w::kClearanceScaleM;
  if (clearance_violation > T(0)) cost += clearance_violation * clearance_violation;
  return cost;
}

}  // namespace violinhand

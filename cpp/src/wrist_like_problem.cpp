#include "violinhand/wrist_like_problem.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace violinhand {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

WristLikeProblem::State WristLikeProblem::RestState() {
  State x;
  x << 0.060, -0.040, 0.070, 0.30, 0.00, 0.20;
  return x;
}

WristLikeProblem::State WristLikeProblem::Scale() {
  State scale;
  scale << wrist_like::kMoveScaleM, wrist_like::kMoveScaleM, wrist_like::kMoveScaleM,
      wrist_like::kTurnScaleRad, wrist_like::kTurnScaleRad, wrist_like::kTurnScaleRad;
  return scale;
}

WristLikeProblem::WristLikeProblem(int frame, const State& previous_state, double frames_per_second)
    : previous_state_(previous_state), cone_cos_(std::cos(wrist_like::kConeHalfAngleRad)) {
  if (frame < 0) throw std::invalid_argument("frame must be >= 0, got " + std::to_string(frame));
  // Frame rates above 1000 are a mistake, not an animation (the synthesis refuses them too).
  constexpr double kMaxFramesPerSecond = 1000.0;
  if (!(frames_per_second > 0 && frames_per_second <= kMaxFramesPerSecond)) {
    throw std::invalid_argument("frames_per_second must lie in (0, 1000], got " +
                                std::to_string(frames_per_second));
  }
  const State rest = RestState();
  double rotation[9];
  wrist_like::RotationMatrix(rest.data() + 3, rotation);
  const double time_s = frame / frames_per_second;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector3d knuckle;
    wrist_like::Apply(rotation, wrist_like::kKnuckleM[k], knuckle.data());
    const Eigen::Vector3d rest_target =
        rest.head<3>() + knuckle +
        wrist_like::kReachM[k] * wrist_like::kRestReachDirection[k].normalized();
    target_m_[k] = rest_target + std::sin(2.0 * kPi * time_s / wrist_like::kTargetPeriodS[k]) *
                                     wrist_like::kTargetAmplitudeM[k];
  }
  Eigen::Vector3d palm;
  wrist_like::Apply(rotation, wrist_like::kPalmM, palm.data());
  clearance_m_ = rest[2] + palm[2];
}

}  // namespace violinhand

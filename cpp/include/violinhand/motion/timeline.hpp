// The active-finger timeline (paper section 4, Figure 2): for every stopped note, the finger
// that plays it goes idle -> pre-fly -> push -> sound -> pull -> post-fly -> idle. The
// timeline turns a fingered score into per-frame pad targets (FrameTargets), the contract
// between the timeline and the per-frame wrist and finger solve.
//
// Frames and units: violin frame (see violin.hpp), metres, seconds.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "violinhand/hand.hpp"
#include "violinhand/violin.hpp"

namespace violinhand {

/// A finger's state in one frame (paper Figure 2).
enum class FingerState : int {
  kIdle = 0,     ///< passive: follows the relaxed pose, no target
  kPreFly = 1,   ///< parabolic flight from where the fingertip was to above its stop point
  kPush = 2,     ///< straight down from above the stop onto the string (no slip)
  kSound = 3,    ///< pad on the stop point (also a finger kept down behind the sounding one)
  kPull = 4,     ///< straight up from the string
  kPostFly = 5,  ///< lifts a little further, then idle
};
constexpr int kFingerStateCount = 6;

/// One frame of the timeline. Violin frame, metres, seconds.
struct FrameTargets {
  double time_s = 0.0;
  std::array<FingerState, kFingerCount> state{};
  /// The pad must be exactly at `target`: push, sound, pull, or a finger kept down.
  std::array<bool, kFingerCount> pad_constrained{};
  /// Pad target of every finger that is not idle; during pre-fly and post-fly a point on the
  /// flight path (a soft target). For one finger across two strings (a fifth) the point
  /// between the two strings' pad targets. Idle fingers: unused (zero).
  std::array<glm::dvec3, kFingerCount> target{};
  /// String under the finger (the lower one for a fifth), -1 if none (idle).
  std::array<int, kFingerCount> string{-1, -1, -1, -1};
  /// Index of the score note whose stop the finger is heading to, holds or leaves; -1 idle.
  std::array<int, kFingerCount> note{-1, -1, -1, -1};
  /// Where the hand is along the fingerboard: distance from the nut of the first finger's
  /// stop in the fingering's position, metres (it moves smoothly during a shift).
  double hand_position_x_m = 0.0;
  /// Strings sounding open in this frame: no finger may touch them.
  std::array<bool, kStringCount> open_string_sounding{};
};

}  // namespace violinhand

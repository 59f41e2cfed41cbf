// Geometry shared by the wrist objective and the passive fingers: closest distances between
// finger segments.
#pragma once

#include <glm/glm.hpp>

namespace violinhand::internal {

/// Distance between the segments [p0, p1] and [q0, q1] (Ericson, "Real-Time Collision
/// Detection", 2005, section 5.1.9), metres.
double SegmentDistance(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& q0,
                       const glm::dvec3& q1);

}  // namespace violinhand::internal

// Module motion: from a fingered score to the left hand's and the bow's motion, frame by
// frame (paper sections 4, 5, 7, 9). The parts live in violinhand/motion/*.hpp.
#pragma once

#include "violinhand/motion/bowing.hpp"
#include "violinhand/motion/synthesis.hpp"
#include "violinhand/motion/timeline.hpp"
#include "violinhand/motion/wrist.hpp"

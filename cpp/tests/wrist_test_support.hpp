// What the tests of the wrist, the networks and the synthesis share: a fixture, frames with
// fingers on their stops, and wrist networks with a known answer.
#pragma once

#include <array>
#include <initializer_list>
#include <vector>

#include "violinhand/motion/wrist_networks.hpp"

namespace violinhand {

/// The adult hand, the default violin and wrist options.
struct Fixture {
  HandModel hand = HandModel::Adult();
  ViolinModel violin;
  WristOptions options;
};

/// A frame's targets with the given fingers sounding, each {finger 0..3, string 0..3,
/// semitones above the open string}, at hand position `hand_x` (metres from the nut).
inline FrameTargets Stopped(const ViolinModel& violin, double hand_x,
                            std::initializer_list<std::array<int, 3>> fingers) {
  FrameTargets t;
  t.hand_position_x_m = hand_x;
  for (const auto& [f, s, n] : fingers) {
    t.state[f] = FingerState::kSound;
    t.pad_constrained[f] = true;
    t.string[f] = s;
    t.target[f] = StopPointOf(violin, s, n).pad_target;
  }
  return t;
}

/// Networks with a known answer, the wrist p whatever the pads: the paper's set whose
/// orientation networks have zero weights and biases, so that every binary-sigmoid unit outputs
/// 1/2, and an output map y = (h - offset) / 1 that sends that 1/2 to p[3..5]; and whose
/// position networks, linear in place of the paper's sigmoid, give p[0..2] less the mean of the
/// pad targets they read (WristNetworks::PositionAnchor), which Predict adds back.
inline WristNetworks ConstantSet(const WristParameters& p) {
  WristNetworks networks = WristNetworks::PaperSet(3);
  for (int k = 0; k < networks.network_count(); ++k) {
    Mlp& net = networks.network(k);
    if (k % 2 == 0) {
      const int inputs = net.input_size();
      const int pads = inputs / 3;
      Mlp linear({inputs, 3}, {Activation::kLinear}, 0);
      std::vector<double> parameters(linear.parameter_count(), 0.0);
      for (int j = 0; j < 3; ++j) {
        for (int pad = 0; pad < pads; ++pad) {
          parameters[linear.weights_offset(0) + j * inputs + 3 * pad + j] = -1.0 / pads;
        }
        parameters[linear.biases_offset(0) + j] = p[j];
      }
      linear.set_parameters(parameters);
      net = linear;
      continue;
    }
    net.set_parameters(std::vector<double>(net.parameter_count(), 0.0));
    AffineMap map{std::vector<double>(3, 1.0), std::vector<double>(3)};
    for (int i = 0; i < 3; ++i) map.offset[i] = 0.5 - p[3 + i];
    net.set_output_map(map);
  }
  return networks;
}

}  // namespace violinhand

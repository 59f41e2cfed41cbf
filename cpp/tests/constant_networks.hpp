// Wrist networks with a known answer, for the tests of NN mode: every member of the paper's
// set predicts the same wrist parameters whatever its input.
#pragma once

#include <vector>

#include "violinhand/motion/wrist_networks.hpp"

namespace violinhand {

/// The paper's set with zero weights and biases, so that every binary-sigmoid unit outputs
/// 1/2, and an output map y = (h - offset) / 1 that sends that 1/2 to p: position networks
/// to p[0..2], orientation networks to p[3..5].
inline WristNetworks ConstantSet(const WristParameters& p) {
  WristNetworks networks = WristNetworks::PaperSet(3);
  for (int k = 0; k < networks.network_count(); ++k) {
    Mlp& net = networks.network(k);
    net.set_parameters(std::vector<double>(net.parameter_count(), 0.0));
    const int first = k % 2 == 0 ? 0 : 3;
    AffineMap map{std::vector<double>(3, 1.0), std::vector<double>(3)};
    for (int i = 0; i < 3; ++i) map.offset[i] = 0.5 - p[first + i];
    net.set_output_map(map);
  }
  return networks;
}

}  // namespace violinhand

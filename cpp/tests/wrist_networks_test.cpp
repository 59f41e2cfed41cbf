#include "violinhand/motion/wrist_networks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "violinhand/motion/synthesis.hpp"
#include "wrist_test_support.hpp"

namespace violinhand {
namespace {

constexpr double kDt60 = 1.0 / 60.0;
// The synthesis' fastest wrist turn.
const double kTurnRate = SynthesisOptions().wrist_top_turn_rate_rad_s;

// The forward pass written out from the saved format's formula (mlp.hpp), with its own loops:
// u = s x + o, h_{l+1} = f_l(W_l h_l + b_l), y = (h_L - o') / s'.
std::vector<double> ReferenceForward(const Mlp& net, const std::vector<double>& x) {
  std::vector<double> h(x.size());
  for (size_t i = 0; i < x.size(); ++i)
    h[i] = net.input_map().scale[i] * x[i] + net.input_map().offset[i];
  for (int l = 0; l < net.layer_count(); ++l) {
    const int n_in = net.layer_sizes()[l], n_out = net.layer_sizes()[l + 1];
    const double* w = net.parameters().data() + net.weights_offset(l);
    const double* b = net.parameters().data() + net.biases_offset(l);
    std::vector<double> next(n_out);
    for (int j = 0; j < n_out; ++j) {
      double s = b[j];
      for (int i = 0; i < n_in; ++i) s += w[j * n_in + i] * h[i];
      switch (net.activations()[l]) {
        case Activation::kBinarySigmoid:
          next[j] = 1.0 / (1.0 + std::exp(-s));
          break;
        case Activation::kTanh:
          next[j] = std::tanh(s);
          break;
        case Activation::kRelu:
          next[j] = std::max(0.0, s);
          break;
        case Activation::kLinear:
          next[j] = s;
          break;
      }
    }
    h = next;
  }
  for (size_t k = 0; k < h.size(); ++k)
    h[k] = (h[k] - net.output_map().offset[k]) / net.output_map().scale[k];
  return h;
}

TEST(WristNetworks, EveryActiveSetPicksTheMemberOfItsExtremeFingers) {
  std::set<std::string> names;
  for (int mask = 0; mask < 16; ++mask) {
    std::array<bool, kFingerCount> constrained{};
    int lowest = -1, highest = -1;
    for (int f = 0; f < kFingerCount; ++f) {
      constrained[f] = (mask >> f) & 1;
      if (!constrained[f]) continue;
      if (lowest < 0) lowest = f;
      highest = f;
    }
    const int member = WristNetworkMember(constrained);
    if (mask == 0) {
      EXPECT_EQ(member, -1);
      continue;
    }
    ASSERT_GE(member, 0);
    const std::array<int, 2> fingers = WristNetworkFingers(member);
    EXPECT_EQ(fingers[0], lowest) << "mask " << mask;
    EXPECT_EQ(fingers[1], highest) << "mask " << mask;
    // The violinist's numbers of the extreme fingers, once if they are the same finger.
    const std::string expected = lowest == highest
                                     ? std::to_string(lowest + 1)
                                     : std::to_string(lowest + 1) + std::to_string(highest + 1);
    EXPECT_EQ(WristNetworkMemberName(member), expected);
    EXPECT_EQ(member < kFingerCount, lowest == highest);
    names.insert(WristNetworkMemberName(member));
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(kWristNetworkMembers));
  EXPECT_THROW(WristNetworkFingers(10), std::out_of_range);
  EXPECT_THROW(WristNetworkFingers(-1), std::out_of_range);
}

TEST(WristNetworks, ThePaperSetHasThePapersTopologies) {
  const WristNetworks set = WristNetworks::PaperSet(1);
  ASSERT_EQ(set.network_count(), 2 * kWristNetworkMembers);
  const auto named = set.Named();
  int parameters = 0;
  for (int m = 0; m < kWristNetworkMembers; ++m) {
    const bool single = m < kFingerCount;
    const Mlp& position = set.network(2 * m);
    const Mlp& orientation = set.network(2 * m + 1);
    EXPECT_EQ(position.layer_sizes(), (std::vector<int>{single ? 3 : 6, 3}));
    EXPECT_EQ(orientation.layer_sizes(), (std::vector<int>{single ? 3 : 6, 6, 3}));
    for (const Mlp* net : {&position, &orientation}) {
      for (Activation a : net->activations()) EXPECT_EQ(a, Activation::kBinarySigmoid);
      parameters += net->parameter_count();
    }
    EXPECT_EQ(named[2 * m].first, "position_" + WristNetworkMemberName(m));
    EXPECT_EQ(named[2 * m + 1].first, "orientation_" + WristNetworkMemberName(m));
  }
  // 4 x (3-3: 12, 3-6-3: 45) + 6 x (6-3: 21, 6-6-3: 63)
  EXPECT_EQ(parameters, 4 * (12 + 45) + 6 * (21 + 63));
  EXPECT_EQ(set.parameter_count(), parameters);
  // Made for the adult hand unless told otherwise.
  WristNetworks trained = set;
  EXPECT_EQ(trained.trained_hand_length_m(), HandLength(HandModel::Adult()));
  trained.set_trained_hand_length_m(0.128);
  EXPECT_EQ(trained.trained_hand_length_m(), 0.128);
  for (double bad : {0.0, -0.1, double(NAN), double(INFINITY)}) {
    EXPECT_THROW(trained.set_trained_hand_length_m(bad), std::invalid_argument);
  }

  const WristNetworks single = WristNetworks::Single({32, 16}, Activation::kRelu, 1);
  EXPECT_EQ(single.network(0).layer_sizes(), (std::vector<int>{16, 32, 16, 6}));
  EXPECT_EQ(single.network(0).activations().back(), Activation::kLinear);
  EXPECT_THROW(WristNetworks::Single({}, Activation::kTanh, 1), std::invalid_argument);
}

// The position outputs are measured from the mean of the pad targets the network reads.
TEST(WristNetworks, PredictIsTheChosenMembersForwardPassFromItsPads) {
  Fixture fx;
  const WristNetworks set = WristNetworks::PaperSet(7);
  WristNetworkWorkspace workspace = set.MakeWorkspace();
  const FrameTargets one = Stopped(fx.violin, StopDistance(fx.violin, 2), {{2, 1, 5}});
  // Fingers 1, 2 and 4 down: the pair NN_14 reads fingers 1 and 4 only.
  const FrameTargets three =
      Stopped(fx.violin, StopDistance(fx.violin, 2), {{0, 2, 2}, {1, 2, 4}, {3, 1, 7}});
  WristParameters p;
  ASSERT_TRUE(set.Predict(one, workspace, &p));
  const glm::dvec3& t = one.target[2];
  const int m3 = 2;
  std::vector<double> position = ReferenceForward(set.network(2 * m3), {t.x, t.y, t.z});
  std::vector<double> orientation = ReferenceForward(set.network(2 * m3 + 1), {t.x, t.y, t.z});
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(p[i], t[i] + position[i], 1e-14);
    EXPECT_NEAR(p[3 + i], orientation[i], 1e-14);
  }
  ASSERT_TRUE(set.Predict(three, workspace, &p));
  const glm::dvec3 &a = three.target[0], &b = three.target[3];
  const int m14 = WristNetworkMember(three.pad_constrained);
  EXPECT_EQ(WristNetworkMemberName(m14), "14");
  position = ReferenceForward(set.network(2 * m14), {a.x, a.y, a.z, b.x, b.y, b.z});
  orientation = ReferenceForward(set.network(2 * m14 + 1), {a.x, a.y, a.z, b.x, b.y, b.z});
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(p[i], 0.5 * (a[i] + b[i]) + position[i], 1e-14);
    EXPECT_NEAR(p[3 + i], orientation[i], 1e-14);
  }
  // The finger in between does not change the prediction.
  FrameTargets moved = three;
  moved.target[1].x += 0.01;
  WristParameters q;
  ASSERT_TRUE(set.Predict(moved, workspace, &q));
  EXPECT_EQ(p, q);
  // No constrained finger: no prediction, p untouched.
  FrameTargets none = one;
  none.pad_constrained = {};
  q = WristParameters::Constant(5.0);
  EXPECT_FALSE(set.Predict(none, workspace, &q));
  EXPECT_EQ(q, WristParameters::Constant(5.0));
}

TEST(WristNetworks, TheSingleNetworkReadsInactiveFingersAtTheirRangesCentre) {
  Fixture fx;
  WristNetworks single = WristNetworks::Single({8}, Activation::kTanh, 2);
  Mlp& net = single.network(0);
  AffineMap map{std::vector<double>(16), std::vector<double>(16)};
  for (int i = 0; i < 16; ++i) {
    map.scale[i] = 10.0 + i;
    map.offset[i] = 0.1 * i - 0.5;
  }
  net.set_input_map(map);
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2), {{1, 0, 4}});
  std::array<double, 16> input{};
  single.Inputs(t, t.pad_constrained, input.data());
  for (int f = 0; f < kFingerCount; ++f) {
    for (int c = 0; c < 3; ++c) {
      const int i = 3 * f + c;
      const double unit = map.scale[i] * input[i] + map.offset[i];
      if (f == 1) {
        EXPECT_EQ(input[i], t.target[1][c]);
      } else {
        EXPECT_NEAR(unit, 0.0, 1e-15) << "finger " << f;
      }
    }
    EXPECT_EQ(input[12 + f], f == 1 ? 1.0 : 0.0);
  }
  WristNetworkWorkspace workspace = single.MakeWorkspace();
  WristParameters p;
  ASSERT_TRUE(single.Predict(t, workspace, &p));
  const std::vector<double> expected = ReferenceForward(net, {input.begin(), input.end()});
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(p[i], (i < 3 ? t.target[1][i] : 0.0) + expected[i], 1e-13);
  }
  // Two fingers down: measured from their mean.
  const FrameTargets two = Stopped(fx.violin, StopDistance(fx.violin, 2), {{0, 1, 2}, {3, 0, 7}});
  single.Inputs(two, two.pad_constrained, input.data());
  ASSERT_TRUE(single.Predict(two, workspace, &p));
  const std::vector<double> from_pads = ReferenceForward(net, {input.begin(), input.end()});
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(p[i], 0.5 * (two.target[0][i] + two.target[3][i]) + from_pads[i], 1e-13);
  }
}

TEST(WristNetworks, NamedNetworksRoundTripAndMisfitsAreRejected) {
  const WristNetworks set = WristNetworks::PaperSet(11);
  std::vector<std::pair<std::string, Mlp>> named;
  for (const auto& [name, net] : set.Named()) named.emplace_back(name, *net);
  named.emplace_back("something_else", Mlp({2, 2}, {Activation::kLinear}));
  const WristNetworks back = WristNetworks::FromNamed(named, WristNetworkKind::kPaperSet);
  for (int k = 0; k < set.network_count(); ++k) {
    EXPECT_EQ(back.network(k).parameters(), set.network(k).parameters());
  }
  auto missing = named;
  missing.erase(missing.begin() + 5);
  EXPECT_THROW(WristNetworks::FromNamed(missing, WristNetworkKind::kPaperSet),
               std::invalid_argument);
  auto misfit = named;
  misfit[0].second = Mlp({6, 3}, {Activation::kBinarySigmoid});  // position_1 takes 3 inputs
  EXPECT_THROW(WristNetworks::FromNamed(misfit, WristNetworkKind::kPaperSet),
               std::invalid_argument);
  EXPECT_THROW(WristNetworks::FromNamed(named, WristNetworkKind::kSingle), std::invalid_argument);
  EXPECT_EQ(WristNetworkKindFromName("single"), WristNetworkKind::kSingle);
  EXPECT_THROW(WristNetworkKindFromName("both"), std::invalid_argument);
}

TEST(WristExamples, SamplesCoverThePositionsStringsAndFingerCombinations) {
  Fixture fx;
  WristExampleOptions options;
  options.seed = 5;
  std::set<int> members, strings, frames;
  int lifted = 0, fifths = 0, with_between = 0;
  const int count = 3000;
  for (int i = 0; i < count; ++i) {
    const FrameTargets t = SampleWristConfiguration(fx.violin, options, i);
    const int member = WristNetworkMember(t.pad_constrained);
    ASSERT_GE(member, 0);
    members.insert(member);
    const std::array<int, 2> extremes = WristNetworkFingers(member);
    EXPECT_LE(std::abs(t.string[extremes[0]] - t.string[extremes[1]]), 1) << "sample " << i;
    for (int f = 0; f < kFingerCount; ++f) {
      if (!t.pad_constrained[f]) continue;
      EXPECT_NE(t.state[f], FingerState::kIdle);
      strings.insert(t.string[f]);
      with_between += f != extremes[0] && f != extremes[1];
      // On the string's pad target at a whole semitone (or midway to the next string's),
      // lifted along the fingerboard normal by at most lift_max_m.
      const double n = std::round(SemitonesAt(fx.violin, t.target[f].x));
      const glm::dvec3 on = StopPointOf(fx.violin, t.string[f], static_cast<int>(n)).pad_target;
      const glm::dvec3 fifth =
          t.string[f] < 3
              ? 0.5 * (on + StopPointOf(fx.violin, t.string[f] + 1, static_cast<int>(n)).pad_target)
              : on;
      const bool is_fifth = std::abs(t.target[f].y - fifth.y) < std::abs(t.target[f].y - on.y);
      const glm::dvec3 base = is_fifth ? fifth : on;
      const glm::dvec3 lift = t.target[f] - base;
      const glm::dvec3 normal = FingerboardNormal(fx.violin, base.y);
      EXPECT_NEAR(glm::length(lift - glm::dot(lift, normal) * normal), 0.0, 2e-4) << "sample " << i;
      EXPECT_GE(glm::dot(lift, normal), -1e-9);
      EXPECT_LE(glm::dot(lift, normal), options.lift_max_m + 1e-9);
      if (f == extremes[0]) {
        lifted += glm::dot(lift, normal) > 1e-6;
        fifths += is_fifth;
      }
    }
    // Fingers on one string stand in their order from the nut.
    for (int a = 0; a < kFingerCount; ++a) {
      for (int b = a + 1; b < kFingerCount; ++b) {
        if (t.pad_constrained[a] && t.pad_constrained[b] && t.string[a] == t.string[b]) {
          EXPECT_LT(t.target[a].x, t.target[b].x) << "sample " << i;
        }
      }
    }
    frames.insert(static_cast<int>(std::round(SemitonesAt(fx.violin, t.hand_position_x_m))));
  }
  EXPECT_EQ(members.size(), static_cast<size_t>(kWristNetworkMembers));
  EXPECT_EQ(strings.size(), static_cast<size_t>(kStringCount));
  // The implied hand positions reach from first position to the tenth.
  EXPECT_LE(*frames.begin(), 2);
  EXPECT_GE(*frames.rbegin(), 16);
  EXPECT_NEAR(lifted / double(count), options.lifted_share, 0.04);
  EXPECT_GT(fifths, 0);
  EXPECT_GT(with_between, 0);
  // A configuration is a function of (seed, index).
  const FrameTargets a = SampleWristConfiguration(fx.violin, options, 17);
  const FrameTargets b = SampleWristConfiguration(fx.violin, options, 17);
  for (int f = 0; f < kFingerCount; ++f) EXPECT_EQ(a.target[f], b.target[f]);
  options.seed = 6;
  int differ = 0;
  for (int i = 0; i < 20; ++i) {
    differ += SampleWristConfiguration(fx.violin, options, i).target !=
              SampleWristConfiguration(fx.violin, WristExampleOptions(), i).target;
  }
  EXPECT_GE(differ, 18);
}

TEST(WristExamples, ImpliedHandPositionIsTheFingersMeanFrame) {
  Fixture fx;
  // First position on the A string: fingers 1-4 on semitones 2, 4, 5, 7; each less its
  // natural offset (0, 1.5, 3, 5) gives frames 2, 2.5, 2, 2.
  const FrameTargets t = Stopped(fx.violin, 0.0, {{0, 2, 2}, {1, 2, 4}, {2, 2, 5}, {3, 2, 7}});
  EXPECT_NEAR(ImpliedHandPosition(fx.violin, t), StopDistance(fx.violin, 8.5 / 4.0), 1e-12);
  FrameTargets none;
  EXPECT_THROW(ImpliedHandPosition(fx.violin, none), std::invalid_argument);
}

TEST(WristExamples, GenerationIsFeasibleAndDeterministicWhateverTheThreads) {
  Fixture fx;
  WristExampleOptions options;
  options.samples = 6;
  options.starts = 2;
  options.seed = 9;
  const WristExampleSet one = GenerateWristExamples(fx.hand, fx.violin, options);
  options.threads = 2;
  int calls = 0, last = 0;
  const WristExampleSet two =
      GenerateWristExamples(fx.hand, fx.violin, options, [&](int done, int total) {
        EXPECT_EQ(total, 6);
        EXPECT_GE(done, last);
        last = done;
        ++calls;
      });
  EXPECT_GE(calls, 1);
  EXPECT_EQ(last, 6);
  ASSERT_EQ(one.examples.size(), two.examples.size());
  EXPECT_EQ(one.sampled, 6);
  EXPECT_EQ(one.examples.size() + one.infeasible, 6u);
  EXPECT_GE(one.examples.size(), 5u);
  EXPECT_GT(one.evaluations, 0);
  FrameSolver solver(fx.hand, fx.violin, options.wrist);
  for (size_t k = 0; k < one.examples.size(); ++k) {
    const WristExample& e = one.examples[k];
    EXPECT_EQ(e.wrist, two.examples[k].wrist);
    // The example's wrist puts every constrained pad on its target, by forward kinematics.
    const HandPose rest = solver.RestPose(e.targets.hand_position_x_m);
    const FrameSolution s =
        solver.SolveWithWrist(e.targets, rest, kDt60, FromWristParameters(options.wrist, e.wrist));
    HandData data;
    ForwardKinematics(fx.hand, s.pose, data);
    for (int f = 0; f < kFingerCount; ++f) {
      if (e.targets.pad_constrained[f]) {
        EXPECT_LE(glm::distance(data.pad_point[f], e.targets.target[f]), 0.0005);
      }
    }
  }
}

TEST(WristExamples, MoreStartsNeverEndHigher) {
  Fixture fx;
  WristExampleOptions options;
  FrameSolver solver(fx.hand, fx.violin, options.wrist);
  for (int i = 0; i < 4; ++i) {
    WristExample single, several;
    single.targets = several.targets = SampleWristConfiguration(fx.violin, options, i);
    options.starts = 1;
    const bool a = SolveTrainingFrame(solver, options, 1, single);
    options.starts = 3;
    const bool b = SolveTrainingFrame(solver, options, 1, several);
    EXPECT_TRUE(b || !a);
    // The first start is the same reference wrist; the others can only lower G.
    if (a && b) EXPECT_LE(several.g, single.g);
  }
  WristExampleOptions bad;
  bad.starts = 0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad = WristExampleOptions();
  bad.pair_share = 1.5;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  const WristOptions training = WristExampleOptions::TrainingWristOptions(WristOptions());
  EXPECT_EQ(training.weight_wrist_shift, 0.0);
}

TEST(WristExamples, SolvingSampledFramesGivesTheGeneratedExamples) {
  Fixture fx;
  WristExampleOptions options;
  options.samples = 5;
  options.starts = 2;
  options.seed = 3;
  const WristExampleSet set = GenerateWristExamples(fx.hand, fx.violin, options);
  // The same draws: the sampled configurations, seeded as GenerateWristExamples seeds them
  // (the stream of ~seed), as a piece's frames might hold them: the hand position
  // elsewhere, a free finger flying to a stop and an open string sounding, none of which an
  // example has.
  std::vector<FrameTargets> frames;
  std::vector<std::uint64_t> indices;
  for (int i = 0; i < options.samples; ++i) {
    FrameTargets frame = SampleWristConfiguration(fx.violin, options, i);
    frame.hand_position_x_m = 0.0;
    for (int f = 0; f < kFingerCount; ++f) {
      if (frame.pad_constrained[f]) continue;
      frame.state[f] = FingerState::kPreFly;
      frame.string[f] = kStringE;
      frame.target[f] = StopPointOf(fx.violin, kStringE, 3).pad_target + glm::dvec3(0, 0, 0.01);
      break;
    }
    frame.open_string_sounding[kStringG] = true;
    const FrameTargets example = ExampleTargets(fx.violin, frame);
    const FrameTargets sampled = SampleWristConfiguration(fx.violin, options, i);
    EXPECT_EQ(example.state, sampled.state);
    EXPECT_EQ(example.string, sampled.string);
    EXPECT_EQ(example.target, sampled.target);
    EXPECT_EQ(example.open_string_sounding, sampled.open_string_sounding);
    EXPECT_EQ(example.hand_position_x_m, sampled.hand_position_x_m);
    frames.push_back(frame);
    indices.push_back(static_cast<std::uint64_t>(i));
  }
  WristExampleOptions solving = options;
  solving.seed = ~options.seed;
  const std::vector<TrainingFrameSolve> one =
      SolveTrainingFrames(fx.hand, fx.violin, solving, frames, indices);
  solving.threads = 2;
  const std::vector<TrainingFrameSolve> two =
      SolveTrainingFrames(fx.hand, fx.violin, solving, frames, indices);
  size_t next = 0;
  for (int i = 0; i < options.samples; ++i) {
    EXPECT_EQ(one[i].wrist, two[i].wrist);
    EXPECT_GT(one[i].evaluations, 0);
    if (!one[i].feasible) continue;
    ASSERT_LT(next, set.examples.size());
    EXPECT_EQ(one[i].wrist, set.examples[next].wrist);
    EXPECT_EQ(one[i].g, set.examples[next].g);
    ++next;
  }
  EXPECT_EQ(next, set.examples.size());
  indices.pop_back();
  EXPECT_THROW(SolveTrainingFrames(fx.hand, fx.violin, solving, frames, indices),
               std::invalid_argument);
}

TEST(WristExamples, RelabellingKeepsOnlyAFeasibleWristOfLowerG) {
  Fixture fx;
  WristExampleOptions options;
  options.starts = 1;
  FrameSolver solver(fx.hand, fx.violin, options.wrist);
  // A labeller that predicts the reference wrist of each frame's hand position shifted by
  // 4 mm across the strings: the Powell solve from there ends elsewhere than from the
  // reference itself.
  std::vector<WristExample> examples;
  for (int i = 0; i < 40; ++i) {
    WristExample e;
    e.targets = SampleWristConfiguration(fx.violin, options, i);
    const HandPose rest = solver.RestPose(e.targets.hand_position_x_m);
    e.wrist = ToWristParameters(options.wrist, rest.wrist);
    e.wrist[1] += 0.004;
    examples.push_back(e);
  }
  WristNetworks labeller = WristNetworks::Single({8}, Activation::kTanh, 2);
  WristTrainOptions train = WristTrainOptions::SingleNetworkTrainOptions();
  train.train.max_epochs = 40;
  train.validation_share = 0.0;
  TrainWristNetworks(labeller, examples, train);
  WristNetworkWorkspace workspace = labeller.MakeWorkspace();
  for (int i = 0; i < 6; ++i) {
    WristExample solved;
    solved.targets = examples[i].targets;
    if (!SolveTrainingFrame(solver, options, 5, solved)) continue;
    // Already lower than any G: kept as it is.
    WristExample floor = solved;
    floor.g = -1.0;
    EXPECT_FALSE(RelabelTrainingFrame(solver, labeller, workspace, floor));
    EXPECT_EQ(floor.wrist, solved.wrist);
    // A label no solve can beat in G is replaced only by a feasible wrist of lower G that puts
    // every constrained pad on its target (forward kinematics).
    WristExample high = solved;
    high.g = std::numeric_limits<double>::infinity();
    int evaluations = 0;
    ASSERT_TRUE(RelabelTrainingFrame(solver, labeller, workspace, high, &evaluations));
    EXPECT_GT(evaluations, 0);
    const FrameSolution s = solver.SolveWithWrist(
        high.targets, solver.RestPose(high.targets.hand_position_x_m), kDt60,
        FromWristParameters(options.wrist, high.wrist));
    HandData data;
    ForwardKinematics(fx.hand, s.pose, data);
    for (int f = 0; f < kFingerCount; ++f) {
      if (high.targets.pad_constrained[f]) {
        EXPECT_LE(glm::distance(data.pad_point[f], high.targets.target[f]), 0.0005);
      }
    }
    // From the real label: never higher in G.
    WristExample again = solved;
    RelabelTrainingFrame(solver, labeller, workspace, again);
    EXPECT_LE(again.g, solved.g);
  }
  // The batch: the same per example, whatever the threads.
  std::vector<WristExample> batch(examples.begin(), examples.begin() + 6);
  for (WristExample& e : batch) e.g = std::numeric_limits<double>::infinity();
  std::vector<WristExample> other = batch;
  const int a = RelabelWristExamples(fx.hand, fx.violin, options, labeller, batch);
  options.threads = 2;
  const int b = RelabelWristExamples(fx.hand, fx.violin, options, labeller, other);
  EXPECT_EQ(a, b);
  EXPECT_GE(a, 1);
  for (size_t k = 0; k < batch.size(); ++k) EXPECT_EQ(batch[k].wrist, other[k].wrist);
}

// Examples whose wrist is a known smooth function of the targets, without the optimiser.
std::vector<WristExample> SyntheticExamples(const ViolinModel& violin, int count,
                                            std::uint64_t seed) {
  WristExampleOptions options;
  options.seed = seed;
  std::vector<WristExample> examples(count);
  for (int i = 0; i < count; ++i) {
    WristExample& e = examples[i];
    e.targets = SampleWristConfiguration(violin, options, i);
    glm::dvec3 mean(0.0);
    int n = 0;
    for (int f = 0; f < kFingerCount; ++f) {
      if (!e.targets.pad_constrained[f]) continue;
      mean += e.targets.target[f];
      ++n;
    }
    mean /= n;
    e.wrist << mean.x + 0.01, 0.03 + 0.5 * mean.y, -0.09 + 0.2 * mean.x, 20.0 * mean.y,
        2.0 * mean.x, 10.0 * mean.y + 1.5 * mean.x;
  }
  return examples;
}

TEST(WristTraining, TheSetLearnsAndRetrainingGivesTheSameWeights) {
  Fixture fx;
  const std::vector<WristExample> examples = SyntheticExamples(fx.violin, 1200, 4);
  WristTrainOptions options;
  options.train.max_epochs = 150;
  options.train.seed = 8;
  WristNetworks a = WristNetworks::PaperSet(1), b = WristNetworks::PaperSet(1);
  const WristTrainSummary sa = TrainWristNetworks(a, examples, options);
  options.threads = 2;
  int last = 0;
  const WristTrainSummary sb = TrainWristNetworks(b, examples, options, [&](int done, int total) {
    EXPECT_EQ(total, 20);
    last = done;
  });
  EXPECT_EQ(last, 20);
  int training = 0;
  for (int k = 0; k < a.network_count(); ++k) {
    EXPECT_EQ(a.network(k).parameters(), b.network(k).parameters()) << sa.names[k];
    EXPECT_LT(sa.summaries[k].final_cost, 0.2 * sa.summaries[k].initial_cost) << sa.names[k];
    EXPECT_GT(sa.validation_examples[k], 0);
    EXPECT_EQ(sa.summaries[k].cost_per_epoch.size(), 150u);
    training += sa.training_examples[k] + sa.validation_examples[k];
  }
  // Every example trained a position and an orientation network.
  EXPECT_EQ(training, 2 * 1200);
  // Held-out examples: the learned map within 5 mm and 0.04 rad (a tenth of the range) of the
  // known one on average
  // (150 epochs; a sigmoid of a linear map spans the range only approximately).
  const std::vector<WristExample> held = SyntheticExamples(fx.violin, 300, 99);
  WristNetworkWorkspace workspace = a.MakeWorkspace();
  double error = 0.0, turn = 0.0;
  for (const WristExample& e : held) {
    WristParameters p;
    ASSERT_TRUE(a.Predict(e.targets, workspace, &p));
    error += (p.head<3>() - e.wrist.head<3>()).norm();
    turn += (p.tail<3>() - e.wrist.tail<3>()).norm();
  }
  EXPECT_LT(error / held.size(), 0.005);
  EXPECT_LT(turn / held.size(), 0.04);
  // Another seed, other weights.
  options.train.seed = 9;
  WristNetworks c = WristNetworks::PaperSet(1);
  TrainWristNetworks(c, examples, options);
  EXPECT_NE(c.network(0).parameters(), a.network(0).parameters());
}

TEST(WristTraining, TheSingleNetworkLearnsEveryActiveSet) {
  Fixture fx;
  const std::vector<WristExample> examples = SyntheticExamples(fx.violin, 1500, 4);
  WristTrainOptions options = WristTrainOptions::SingleNetworkTrainOptions();
  options.train.max_epochs = 60;
  WristNetworks single = WristNetworks::Single({32}, Activation::kTanh, 1);
  const WristTrainSummary summary = TrainWristNetworks(single, examples, options);
  ASSERT_EQ(summary.names, std::vector<std::string>{"single"});
  EXPECT_EQ(summary.training_examples[0] + summary.validation_examples[0], 1500);
  EXPECT_LT(summary.summaries[0].final_cost, 0.1 * summary.summaries[0].initial_cost);
}

TEST(NetworkMode, NoConstrainedFingerDriftsToTheRestPoseWithTheTimeConstant) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const WristNetworks set = WristNetworks::PaperSet(1);
  WristNetworkWorkspace workspace = set.MakeWorkspace();
  NetworkWristOptions options;
  FrameTargets open;  // every finger idle: an open string
  open.hand_position_x_m = StopDistance(fx.violin, 2);
  HandPose previous = solver.RestPose(open.hand_position_x_m);
  WristParameters offset;
  offset << 0.004, -0.003, 0.002, 0.05, -0.02, 0.03;
  const WristParameters rest = ToWristParameters(
      fx.options, ReferenceWrist(fx.hand, fx.violin, fx.options, open.hand_position_x_m));
  previous.wrist = FromWristParameters(fx.options, rest + offset);
  NetworkFrameInfo info;
  const double dt = 0.1;
  const FrameSolution s =
      SolveFrameWithNetworks(solver, set, workspace, options, open, previous, dt, kTurnRate, &info);
  EXPECT_FALSE(info.predicted);
  EXPECT_EQ(info.member, -1);
  EXPECT_FALSE(info.polished);
  const WristParameters got = ToWristParameters(fx.options, s.pose.wrist);
  const WristParameters expected = rest + offset * std::exp(-dt / options.rest_time_constant_s);
  EXPECT_LT((got - expected).norm(), 1e-12);
}

// The frame the optimisation mode settles into from the rest pose, holding t's stops.
FrameSolution Settled(FrameSolver& solver, const FrameTargets& t) {
  HandPose pose = solver.RestPose(t.hand_position_x_m);
  FrameSolution optimised;
  for (int k = 0; k < 5; ++k) pose = (optimised = solver.Solve(t, pose, kDt60)).pose;
  return optimised;
}

// A two-finger frame (first and third fingers on the A and D strings in first position), the
// optimisation mode's settled wrist for it, and networks that answer that wrist moved
// `offset_m` along its third parameter (toward the fingerboard for a negative offset), with
// their workspace and the frame before already at their wrist.
struct OffsetNetworksFrame {
  /// The frame by NN mode with these networks, at 60 fps.
  FrameSolution Solve(FrameSolver& solver, const NetworkWristOptions& options,
                      NetworkFrameInfo* info) {
    return SolveFrameWithNetworks(solver, set, workspace, options, targets, previous, kDt60,
                                  kTurnRate, info);
  }

  FrameTargets targets;
  FrameSolution optimised;
  WristNetworks set;
  WristNetworkWorkspace workspace;
  HandPose previous;
};
OffsetNetworksFrame OffsetNetworks(const Fixture& fx, FrameSolver& solver, double offset_m) {
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2), {{0, 1, 2}, {2, 1, 5}});
  const FrameSolution optimised = Settled(solver, t);
  WristParameters wrong = ToWristParameters(fx.options, optimised.pose.wrist);
  wrong[2] += offset_m;
  HandPose previous = optimised.pose;
  previous.wrist = FromWristParameters(fx.options, wrong);
  WristNetworks set = ConstantSet(wrong);
  WristNetworkWorkspace workspace = set.MakeWorkspace();
  return {t, optimised, std::move(set), std::move(workspace), previous};
}

TEST(NetworkMode, TheWristFollowsTheNetworksAtMostAtTheHandsTopSpeed) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  const FrameTargets t = Stopped(fx.violin, StopDistance(fx.violin, 2), {{1, 2, 4}});
  // Predict where the optimiser puts this frame.
  const FrameSolution optimised = Settled(solver, t);
  const WristParameters target = ToWristParameters(fx.options, optimised.pose.wrist);
  const WristNetworks set = ConstantSet(target);
  WristNetworkWorkspace workspace = set.MakeWorkspace();
  NetworkWristOptions options;
  options.repair = WristRepair();  // the networks' wrist as it is
  NetworkFrameInfo info;
  // From where the networks point: the wrist is the networks' and the frame feasible.
  FrameSolution s = SolveFrameWithNetworks(solver, set, workspace, options, t, optimised.pose,
                                           kDt60, kTurnRate, &info);
  EXPECT_TRUE(info.predicted);
  EXPECT_EQ(WristNetworkMemberName(info.member), "2");
  EXPECT_LT((ToWristParameters(fx.options, s.pose.wrist) - target).norm(), 1e-12);
  EXPECT_TRUE(s.feasible);
  HandData data;
  ForwardKinematics(fx.hand, s.pose, data);
  EXPECT_LE(glm::distance(data.pad_point[1], t.target[1]), 0.0005);
  // From 5 cm and 0.5 rad away: one frame covers top speed x dt and turn rate x dt (to a
  // part in a million, the margin it keeps below them).
  HandPose far = optimised.pose;
  WristParameters away = target;
  away[0] -= 0.05;
  away[5] += 0.5;
  far.wrist = FromWristParameters(fx.options, away);
  s = SolveFrameWithNetworks(solver, set, workspace, options, t, far, kDt60, kTurnRate, &info);
  const WristState& got = s.pose.wrist;
  EXPECT_NEAR(glm::distance(got.position, far.wrist.position), fx.hand.wrist_top_speed_mps * kDt60,
              2e-6 * fx.hand.wrist_top_speed_mps * kDt60);
  // The turn between the orientations, from the rotation matrices' trace: 1 + 2 cos(angle).
  const glm::dmat3 relative =
      glm::mat3_cast(far.wrist.orientation) * glm::transpose(glm::mat3_cast(got.orientation));
  const double trace = relative[0][0] + relative[1][1] + relative[2][2];
  EXPECT_NEAR(std::acos(0.5 * (trace - 1.0)), kTurnRate * kDt60, 2e-6 * kTurnRate * kDt60);
  // On the way toward the networks' wrist: both moves shrink the distance to it.
  const WristParameters reached = ToWristParameters(fx.options, got);
  EXPECT_LT((reached - target).norm(), (away - target).norm());
  EXPECT_GT(reached[0], away[0]);
}

TEST(NetworkMode, APolishFromTheNetworksWristReachesAStopTheyMiss) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  // Networks that put the wrist 3 cm too close to the fingerboard: a knuckle goes into the
  // instrument (the stops stay within reach; the reach steps below take a wrist too far).
  OffsetNetworksFrame frame = OffsetNetworks(fx, solver, -0.03);
  ASSERT_TRUE(frame.optimised.feasible);
  NetworkWristOptions options;
  options.repair = WristRepair();  // neither reach steps nor polish
  options.hold_or_solve_infeasible = false;
  NetworkFrameInfo info;
  const FrameSolution raw = frame.Solve(solver, options, &info);
  EXPECT_FALSE(raw.feasible);
  EXPECT_FALSE(info.polished);
  options.repair.polish_infeasible = true;
  const FrameSolution polished = frame.Solve(solver, options, &info);
  EXPECT_TRUE(info.polished);
  EXPECT_GT(polished.wrist_summary.evaluations, 0);
  EXPECT_TRUE(polished.feasible);
  HandData data;
  ForwardKinematics(fx.hand, polished.pose, data);
  for (int f : {0, 2}) EXPECT_LE(glm::distance(data.pad_point[f], frame.targets.target[f]), 0.0005);
  EXPECT_LT(polished.g, raw.g);
}

// The reach steps: a wrist 3 cm too far from the fingerboard, which leaves the stops out of
// reach, is moved onto both stops without any evaluation of G and by less than the offset,
// and G (its IK-residual term) falls from the raw wrist's.
TEST(NetworkMode, ReachStepsMoveTheNetworksWristOntoTheStopsWithoutPowell) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  OffsetNetworksFrame frame = OffsetNetworks(fx, solver, 0.03);
  ASSERT_TRUE(frame.optimised.feasible);
  NetworkWristOptions options;
  options.repair.polish_infeasible = false;
  NetworkFrameInfo info;
  const FrameSolution reached = frame.Solve(solver, options, &info);
  EXPECT_TRUE(reached.feasible);
  EXPECT_FALSE(info.polished);
  EXPECT_GT(info.reach_steps, 0);
  EXPECT_LT(info.reach_steps, options.repair.reach_iterations);
  EXPECT_EQ(reached.wrist_summary.evaluations, 0);
  HandData data;
  ForwardKinematics(fx.hand, reached.pose, data);
  for (int f : {0, 2}) {
    EXPECT_LE(glm::distance(data.pad_point[f], frame.targets.target[f]),
              options.repair.reach_tolerance_m);
  }
  EXPECT_LT(glm::distance(reached.pose.wrist.position, frame.previous.wrist.position), 0.03);
  options.repair = WristRepair();
  options.hold_or_solve_infeasible = false;
  const FrameSolution raw = frame.Solve(solver, options, &info);
  EXPECT_FALSE(raw.feasible);
  EXPECT_LT(reached.g, raw.g);
}

// A frame with nothing to repair the networks' wrist, without NN mode's fallback for a frame
// left infeasible (`raw`) and with it; `info` is the latter's.
struct FallbackFrames {
  FrameSolution raw, fallback;
};
FallbackFrames WithAndWithoutFallback(FrameSolver& solver, OffsetNetworksFrame& frame,
                                      NetworkFrameInfo* info) {
  NetworkWristOptions options;
  options.repair = WristRepair();  // neither reach steps nor polish
  options.hold_or_solve_infeasible = false;
  FallbackFrames out;
  out.raw = frame.Solve(solver, options, info);
  options.hold_or_solve_infeasible = true;
  out.fallback = frame.Solve(solver, options, info);
  return out;
}

// Whether the frame's two constrained pads lie on their stops at `pose` (forward kinematics).
bool PadsOnStops(const HandModel& hand, const OffsetNetworksFrame& frame, const HandPose& pose) {
  HandData data;
  ForwardKinematics(hand, pose, data);
  for (int f : {0, 2}) {
    if (glm::distance(data.pad_point[f], frame.targets.target[f]) > 0.0005) return false;
  }
  return true;
}

// Networks that put the wrist 3 cm too close to the fingerboard, the frame before at the
// optimiser's wrist and a hand fast enough to get to theirs in one frame: their wrist
// presses a knuckle into the instrument, and with nothing else to repair it the hand holds
// the wrist of the frame before, where the stops are reached and nothing collides.
TEST(NetworkMode, AFrameLeftInfeasibleHoldsTheWristOfTheFrameBefore) {
  Fixture fx;
  HandModel fast = fx.hand;
  fast.wrist_top_speed_mps = 10.0;
  FrameSolver solver(fast, fx.violin, fx.options);
  OffsetNetworksFrame frame = OffsetNetworks(fx, solver, -0.03);
  frame.previous = frame.optimised.pose;
  NetworkFrameInfo info;
  const FallbackFrames s = WithAndWithoutFallback(solver, frame, &info);
  ASSERT_FALSE(s.raw.feasible);
  EXPECT_TRUE(info.held);
  EXPECT_FALSE(info.polished);
  EXPECT_TRUE(s.fallback.feasible);
  EXPECT_EQ(s.fallback.pose.wrist.position, frame.previous.wrist.position);
  // (normalised again: to rounding)
  EXPECT_NEAR(
      std::abs(glm::dot(s.fallback.pose.wrist.orientation, frame.previous.wrist.orientation)),
      1.0, 1e-14);
  EXPECT_TRUE(PadsOnStops(fx.hand, frame, s.fallback.pose));
}

// The same networks with the frame before at their own wrist: holding it collides as well,
// so the frame is solved as in the optimisation mode, onto both stops and to a lower G.
TEST(NetworkMode, AFrameLeftInfeasibleWhereTheFrameBeforeWasTooIsSolved) {
  Fixture fx;
  FrameSolver solver(fx.hand, fx.violin, fx.options);
  OffsetNetworksFrame frame = OffsetNetworks(fx, solver, -0.03);
  NetworkFrameInfo info;
  const FallbackFrames s = WithAndWithoutFallback(solver, frame, &info);
  ASSERT_FALSE(s.raw.feasible);
  EXPECT_FALSE(info.held);
  EXPECT_TRUE(info.polished);
  EXPECT_TRUE(s.fallback.feasible);
  EXPECT_GT(s.fallback.evaluations, 0);
  EXPECT_TRUE(PadsOnStops(fx.hand, frame, s.fallback.pose));
  EXPECT_LT(s.fallback.g, s.raw.g);
}

// Networks that answer the optimiser's wrist, the frame before 3 cm nearer the fingerboard
// (a knuckle in the instrument), a hand too slow to leave it in one frame (5 cm/s) and a
// shift term so heavy that every search anchored there stays near it: the networks' wrist
// at the top speed, its polish, the held wrist and the optimisation mode's solve without
// its rescue all collide. G without the shift term from the networks' wrist
// (SolveWithoutShift) finds the wrist that reaches both stops, and the frame takes it. The
// optimisation mode's rescue ends with the same from the reference wrist, and finds it too.
TEST(NetworkMode, AFrameHeldInACollisionByTheShiftTermTakesTheTrainingModesAnswer) {
  Fixture fx;
  FrameSolver settle(fx.hand, fx.violin, fx.options);
  OffsetNetworksFrame frame = OffsetNetworks(fx, settle, 0.0);
  ASSERT_TRUE(frame.optimised.feasible);
  WristParameters pressed = ToWristParameters(fx.options, frame.optimised.pose.wrist);
  pressed[2] -= 0.03;
  frame.previous.wrist = FromWristParameters(fx.options, pressed);
  WristOptions heavy = fx.options;
  heavy.weight_wrist_shift = 1e6;
  heavy.rescue_infeasible = false;
  HandModel slow = fx.hand;
  slow.wrist_top_speed_mps = 0.05;
  FrameSolver solver(slow, fx.violin, heavy);
  WristRepair steps_only = NetworkWristOptions().repair;
  steps_only.polish_infeasible = false;
  ASSERT_FALSE(
      solver.SolveWithWrist(frame.targets, frame.previous, kDt60, frame.previous.wrist, steps_only)
          .feasible);
  ASSERT_FALSE(solver.Solve(frame.targets, frame.previous, kDt60).feasible);
  NetworkFrameInfo info;
  const FrameSolution s = frame.Solve(solver, NetworkWristOptions(), &info);
  EXPECT_TRUE(s.feasible);
  EXPECT_TRUE(info.polished);
  EXPECT_FALSE(info.held);
  EXPECT_TRUE(PadsOnStops(fx.hand, frame, s.pose));
  // Near the optimiser's wrist, where the networks pointed.
  EXPECT_LT(glm::distance(s.pose.wrist.position, frame.optimised.pose.wrist.position), 0.005);
  heavy.rescue_infeasible = true;
  FrameSolver rescuing(slow, fx.violin, heavy);
  const FrameSolution solved = rescuing.Solve(frame.targets, frame.previous, kDt60);
  EXPECT_TRUE(solved.feasible);
  EXPECT_TRUE(PadsOnStops(fx.hand, frame, solved.pose));
}

}  // namespace
}  // namespace violinhand

// The wrist networks (paper section 6): the set and the single network, their examples from
// the training-mode optimisation, their training, and NN mode's per-frame solve.
#include "violinhand/motion/wrist_networks.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "violinhand/random.hpp"

namespace violinhand {
namespace {

// Member m's fingers, in the order of the header (the singles, then the pairs).
constexpr std::array<std::array<int, 2>, kWristNetworkMembers> kMemberFingers{
    {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};

constexpr int kCoordinates = 3;
constexpr int kPositionOutputs = 3;
constexpr int kOrientationOutputs = 3;
// The paper's hidden layer of the orientation networks (section 6.1).
constexpr int kOrientationHidden = 6;
// The frame interval the training-mode solve steps the passive fingers by (60 fps); an
// example has no real previous frame, so any frame-rate interval serves.
constexpr double kTrainingDt_s = 1.0 / 60.0;

// The networks' wrist is followed at this share of the top speeds: just below them, so that
// the turn measured again between the two orientations (an arccosine near 1, which rounding
// shifts by about 1e-8 rad) stays within them.
constexpr double kTopSpeedShare = 1.0 - 1e-6;

bool IsSingleFinger(int member) { return member < kFingerCount; }

// A seed of its own for each (seed, index): SplitMix64's finaliser (Steele, Lea and Flood
// 2014) over both, so that neighbouring indices give unrelated streams.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t index) { return Mix(Mix(seed) ^ index); }

void Require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

// Runs work(i, worker) for i = 0..count-1 on `threads` workers (0 the calling thread, the
// others started here); the calling thread alone calls progress(done, count), after each
// item it finishes and once at the end. The first exception is rethrown here after every
// worker has stopped.
template <typename Work>
void ParallelFor(int count, int threads, const Work& work,
                 const std::function<void(int, int)>& progress) {
  std::atomic<int> next{0}, done{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto run = [&](int worker) {
    for (int i = next++; i < count; i = next++) {
      try {
        work(i, worker);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = count;
      }
      ++done;
      if (worker == 0 && progress) progress(done.load(), count);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, count); ++t) pool.emplace_back(run, t);
  run(0);
  for (std::thread& thread : pool) thread.join();
  if (failure) std::rethrow_exception(failure);
  if (progress) progress(count, count);
}

}  // namespace

int WristNetworkMember(const std::array<bool, kFingerCount>& constrained) {
  int first = -1, last = -1;
  for (int f = 0; f < kFingerCount; ++f) {
    if (!constrained[f]) continue;
    if (first < 0) first = f;
    last = f;
  }
  if (first < 0) return -1;
  for (int m = 0; m < kWristNetworkMembers; ++m) {
    if (kMemberFingers[m][0] == first && kMemberFingers[m][1] == last) return m;
  }
  return -1;  // not reached: every (first, last) is a member
}

std::array<int, 2> WristNetworkFingers(int member) {
  if (member < 0 || member >= kWristNetworkMembers) {
    throw std::out_of_range("network member must be 0..9, got " + std::to_string(member));
  }
  return kMemberFingers[member];
}

std::string WristNetworkMemberName(int member) {
  const std::array<int, 2> f = WristNetworkFingers(member);
  return IsSingleFinger(member) ? std::to_string(f[0] + 1)
                                : std::to_string(f[0] + 1) + std::to_string(f[1] + 1);
}

const char* WristNetworkKindName(WristNetworkKind kind) {
  return kind == WristNetworkKind::kSingle ? "single" : "paper_set";
}

WristNetworkKind WristNetworkKindFromName(const std::string& name) {
  if (name == "paper_set") return WristNetworkKind::kPaperSet;
  if (name == "single") return WristNetworkKind::kSingle;
  throw std::invalid_argument("network kind must be 'paper_set' or 'single', got '" + name + "'");
}

WristNetworks::WristNetworks(WristNetworkKind kind, std::vector<Mlp> networks)
    : kind_(kind),
      networks_(std::move(networks)),
      trained_hand_length_m_(HandLength(HandModel::Adult())) {}

void WristNetworks::set_trained_hand_length_m(double length_m) {
  Require(length_m > 0.0 && std::isfinite(length_m),
          "WristNetworks.trained_hand_length_m must be positive and finite, got " +
              std::to_string(length_m));
  trained_hand_length_m_ = length_m;
}

WristNetworks WristNetworks::PaperSet(std::uint64_t seed) {
  std::vector<Mlp> networks;
  const Activation s = Activation::kBinarySigmoid;
  for (int m = 0; m < kWristNetworkMembers; ++m) {
    const int inputs = (IsSingleFinger(m) ? 1 : 2) * kCoordinates;
    networks.emplace_back(std::vector<int>{inputs, kPositionOutputs}, std::vector<Activation>{s},
                          seed + 2 * m);
    networks.emplace_back(std::vector<int>{inputs, kOrientationHidden, kOrientationOutputs},
                          std::vector<Activation>{s, s}, seed + 2 * m + 1);
  }
  return WristNetworks(WristNetworkKind::kPaperSet, std::move(networks));
}

WristNetworks WristNetworks::Single(const std::vector<int>& hidden, Activation activation,
                                    std::uint64_t seed) {
  Require(!hidden.empty(), "the single network needs at least one hidden layer");
  std::vector<int> sizes{kSingleNetworkInputs};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(kWristParameterCount);
  std::vector<Activation> activations(hidden.size(), activation);
  activations.push_back(Activation::kLinear);
  std::vector<Mlp> networks;
  networks.emplace_back(sizes, activations, seed);
  return WristNetworks(WristNetworkKind::kSingle, std::move(networks));
}

WristNetworks WristNetworks::FromNamed(const std::vector<std::pair<std::string, Mlp>>& networks,
                                       WristNetworkKind kind) {
  const auto find = [&](const std::string& name, int inputs, int outputs) {
    for (const auto& [n, net] : networks) {
      if (n != name) continue;
      Require(net.input_size() == inputs && net.output_size() == outputs,
              "network '" + name + "' must map " + std::to_string(inputs) + " inputs to " +
                  std::to_string(outputs) + " outputs, got " + std::to_string(net.input_size()) +
                  " to " + std::to_string(net.output_size()));
      return net;
    }
    throw std::invalid_argument("no network '" + name + "' among the networks given");
  };
  std::vector<Mlp> found;
  if (kind == WristNetworkKind::kSingle) {
    found.push_back(find("single", kSingleNetworkInputs, kWristParameterCount));
  } else {
    for (int m = 0; m < kWristNetworkMembers; ++m) {
      const int inputs = (IsSingleFinger(m) ? 1 : 2) * kCoordinates;
      const std::string name = WristNetworkMemberName(m);
      found.push_back(find("position_" + name, inputs, kPositionOutputs));
      found.push_back(find("orientation_" + name, inputs, kOrientationOutputs));
    }
  }
  return WristNetworks(kind, std::move(found));
}

std::vector<std::pair<std::string, const Mlp*>> WristNetworks::Named() const {
  std::vector<std::pair<std::string, const Mlp*>> named;
  if (kind_ == WristNetworkKind::kSingle) {
    named.emplace_back("single", &networks_[0]);
    return named;
  }
  for (int m = 0; m < kWristNetworkMembers; ++m) {
    const std::string name = WristNetworkMemberName(m);
    named.emplace_back("position_" + name, &networks_[2 * m]);
    named.emplace_back("orientation_" + name, &networks_[2 * m + 1]);
  }
  return named;
}

int WristNetworks::parameter_count() const {
  int count = 0;
  for (const Mlp& net : networks_) count += net.parameter_count();
  return count;
}

WristNetworkWorkspace WristNetworks::MakeWorkspace() const {
  WristNetworkWorkspace workspace;
  for (const Mlp& net : networks_) workspace.networks.emplace_back(net);
  return workspace;
}

void WristNetworks::Inputs(const FrameTargets& targets,
                           const std::array<bool, kFingerCount>& constrained, double* input) const {
  if (kind_ == WristNetworkKind::kSingle) {
    const AffineMap& map = networks_[0].input_map();
    for (int f = 0; f < kFingerCount; ++f) {
      for (int c = 0; c < kCoordinates; ++c) {
        const int i = kCoordinates * f + c;
        // Inactive: the value the input map sends to 0, the centre of the training range.
        input[i] = constrained[f] ? targets.target[f][c] : -map.offset[i] / map.scale[i];
      }
      input[kCoordinates * kFingerCount + f] = constrained[f] ? 1.0 : 0.0;
    }
    return;
  }
  const int member = WristNetworkMember(constrained);
  if (member < 0) throw std::invalid_argument("no constrained finger: no member applies");
  const std::array<int, 2> fingers = kMemberFingers[member];
  const int count = IsSingleFinger(member) ? 1 : 2;
  for (int k = 0; k < count; ++k) {
    for (int c = 0; c < kCoordinates; ++c) {
      input[kCoordinates * k + c] = targets.target[fingers[k]][c];
    }
  }
}

glm::dvec3 WristNetworks::PositionAnchor(const FrameTargets& targets,
                                         const std::array<bool, kFingerCount>& constrained) const {
  const int member = WristNetworkMember(constrained);
  if (member < 0) throw std::invalid_argument("no constrained finger: no anchor");
  return Anchor(targets, constrained, member);
}

glm::dvec3 WristNetworks::Anchor(const FrameTargets& targets,
                                 const std::array<bool, kFingerCount>& constrained,
                                 int member) const {
  std::array<bool, kFingerCount> read = constrained;
  if (kind_ == WristNetworkKind::kPaperSet) {
    read = {};
    for (const int f : kMemberFingers[member]) read[f] = true;
  }
  glm::dvec3 sum(0.0);
  int count = 0;
  for (int f = 0; f < kFingerCount; ++f) {
    if (!read[f]) continue;
    sum += targets.target[f];
    ++count;
  }
  return sum / static_cast<double>(count);
}

bool WristNetworks::Predict(const FrameTargets& targets, WristNetworkWorkspace& workspace,
                            WristParameters* p) const {
  const int member = WristNetworkMember(targets.pad_constrained);
  if (member < 0) return false;
  Inputs(targets, targets.pad_constrained, workspace.input.data());
  if (kind_ == WristNetworkKind::kSingle) {
    Forward(networks_[0], workspace.networks[0], workspace.input.data(), p->data());
  } else {
    Forward(networks_[2 * member], workspace.networks[2 * member], workspace.input.data(),
            p->data());
    Forward(networks_[2 * member + 1], workspace.networks[2 * member + 1], workspace.input.data(),
            p->data() + kPositionOutputs);
  }
  const glm::dvec3 anchor = Anchor(targets, targets.pad_constrained, member);
  for (int c = 0; c < kCoordinates; ++c) (*p)[c] += anchor[c];
  return true;
}

// ---------------------------------------------------------------------------------------

WristOptions WristExampleOptions::TrainingWristOptions(const WristOptions& base) {
  WristOptions options = base;
  options.weight_wrist_shift = kTrainingWristShiftWeight;
  options.weight_wrist_rest = kTrainingWristRestWeight;
  return options;
}

void WristExampleOptions::Validate() const {
  const auto share = [](double v, const char* name) {
    Require(v >= 0.0 && v <= 1.0, std::string("WristExampleOptions.") + name +
                                      " must lie in [0, 1], got " + std::to_string(v));
  };
  Require(samples >= 1, "WristExampleOptions.samples must be >= 1, got " + std::to_string(samples));
  Require(lowest_frame >= 1 && highest_frame >= lowest_frame,
          "WristExampleOptions frames must satisfy 1 <= lowest_frame <= highest_frame, got " +
              std::to_string(lowest_frame) + " and " + std::to_string(highest_frame));
  for (int f = 0; f < kFingerCount; ++f) {
    Require(!stop_offsets[f].empty(),
            "WristExampleOptions.stop_offsets[" + std::to_string(f) + "] must not be empty");
    for (int offset : stop_offsets[f]) {
      Require(offset >= -2 && offset <= 8,
              "WristExampleOptions.stop_offsets must lie in "
              "-2..8 semitones, got " +
                  std::to_string(offset));
    }
  }
  share(pair_share, "pair_share");
  share(in_between_share, "in_between_share");
  share(fifth_share, "fifth_share");
  share(lifted_share, "lifted_share");
  Require(
      lift_max_m >= 0.0 && lift_max_m <= 0.02,
      "WristExampleOptions.lift_max_m must lie in [0, 0.02] m, got " + std::to_string(lift_max_m));
  Require(starts >= 1, "WristExampleOptions.starts must be >= 1, got " + std::to_string(starts));
  Require(start_position_m >= 0.0 && start_rotation_rad >= 0.0,
          "WristExampleOptions start steps must be >= 0");
  Require(threads >= 1, "WristExampleOptions.threads must be >= 1, got " + std::to_string(threads));
  wrist.Validate();
}

FrameTargets SampleWristConfiguration(const ViolinModel& violin, const WristExampleOptions& options,
                                      int index) {
  DeterministicRandom random(StreamSeed(options.seed, static_cast<std::uint64_t>(index)));
  const int highest_stop = HighestSemitone(violin);
  const auto pick = [&](const std::vector<int>& choices) {
    return choices[random.Index(choices.size())];
  };
  // Redraw until the fingers stand in order along a string and inside the fingerboard.
  for (;;) {
    FrameTargets t;
    const int frame =
        options.lowest_frame +
        static_cast<int>(random.Index(options.highest_frame - options.lowest_frame + 1));
    std::array<int, kFingerCount> stop{}, string{-1, -1, -1, -1};
    bool fifth = false;
    if (random.Uniform() < options.pair_share) {
      const int pair =
          kFingerCount + static_cast<int>(random.Index(kWristNetworkMembers - kFingerCount));
      const int i = kMemberFingers[pair][0], j = kMemberFingers[pair][1];
      string[i] = static_cast<int>(random.Index(kStringCount));
      string[j] = string[i] + static_cast<int>(random.Index(3)) - 1;
      if (string[j] < 0 || string[j] >= kStringCount) continue;
      stop[i] = frame + pick(options.stop_offsets[i]);
      stop[j] = frame + pick(options.stop_offsets[j]);
      if (string[i] == string[j] && stop[i] >= stop[j]) continue;
      for (int k = i + 1; k < j; ++k) {
        if (random.Uniform() >= options.in_between_share) continue;
        const int s = random.Uniform() < 0.5 ? string[i] : string[j];
        const int n = frame + pick(options.stop_offsets[k]);
        // Fingers on one string stand in their order from the nut.
        bool blocked = false;
        for (int g = 0; g < kFingerCount; ++g) {
          if (string[g] != s || g == k) continue;
          blocked |= g < k ? n <= stop[g] : n >= stop[g];
        }
        if (blocked) continue;
        string[k] = s;
        stop[k] = n;
      }
    } else {
      const int f = static_cast<int>(random.Index(kFingerCount));
      string[f] = static_cast<int>(random.Index(kStringCount));
      stop[f] = frame + pick(options.stop_offsets[f]);
      fifth = string[f] + 1 < kStringCount && random.Uniform() < options.fifth_share;
    }
    const double lift =
        random.Uniform() < options.lifted_share ? random.Uniform(0.0, options.lift_max_m) : 0.0;
    bool inside = true;
    for (int f = 0; f < kFingerCount; ++f) {
      if (string[f] < 0) continue;
      if (stop[f] < 1 || stop[f] > highest_stop) {
        inside = false;
        break;
      }
      glm::dvec3 target = StopPointOf(violin, string[f], stop[f]).pad_target;
      if (fifth) target = 0.5 * (target + StopPointOf(violin, string[f] + 1, stop[f]).pad_target);
      target += lift * FingerboardNormal(violin, target.y);
      t.state[f] = lift > 0.0 ? FingerState::kPush : FingerState::kSound;
      t.pad_constrained[f] = true;
      t.string[f] = string[f];
      t.target[f] = target;
    }
    if (!inside) continue;
    t.hand_position_x_m = ImpliedHandPosition(violin, t);
    return t;
  }
}

FrameTargets ExampleTargets(const ViolinModel& violin, const FrameTargets& frame) {
  FrameTargets example;
  for (int f = 0; f < kFingerCount; ++f) {
    if (!frame.pad_constrained[f]) continue;
    example.state[f] = frame.state[f];
    example.pad_constrained[f] = true;
    example.target[f] = frame.target[f];
    example.string[f] = frame.string[f];
  }
  example.hand_position_x_m = ImpliedHandPosition(violin, example);
  return example;
}

double ImpliedHandPosition(const ViolinModel& violin, const FrameTargets& targets) {
  double frame = 0.0;
  int count = 0;
  for (int f = 0; f < kFingerCount; ++f) {
    if (!targets.pad_constrained[f]) continue;
    frame += SemitonesAt(violin, targets.target[f].x) - kFingerSemitoneOffset[f];
    ++count;
  }
  if (count == 0) throw std::invalid_argument("no constrained finger: no hand position implied");
  return StopDistance(violin, frame / count);
}

namespace {

// One training-mode Powell solve of `targets` from wrist parameters `start`, the fingers at
// `rest`'s angles (an example has no previous frame).
FrameSolution SolveTrainingFrom(FrameSolver& solver, const FrameTargets& targets,
                                const HandPose& rest, const WristParameters& start) {
  HandPose previous = rest;
  previous.wrist = FromWristParameters(solver.options(), start);
  solver.Reset();
  return solver.Solve(targets, previous, kTrainingDt_s);
}

}  // namespace

bool SolveTrainingFrame(FrameSolver& solver, const WristExampleOptions& options,
                        std::uint64_t random_seed, WristExample& example, int* evaluations) {
  const WristOptions& wrist_options = solver.options();
  DeterministicRandom random(random_seed);
  const HandPose rest = solver.RestPose(example.targets.hand_position_x_m);
  const WristParameters reference = ToWristParameters(wrist_options, rest.wrist);
  bool feasible = false;
  double best = std::numeric_limits<double>::infinity();
  for (int s = 0; s < options.starts; ++s) {
    WristParameters start = reference;
    if (s > 0) {
      for (int i = 0; i < kWristParameterCount; ++i) {
        const double step = i < 3 ? options.start_position_m : options.start_rotation_rad;
        start[i] += random.Uniform(-step, step);
      }
    }
    const FrameSolution solution = SolveTrainingFrom(solver, example.targets, rest, start);
    if (evaluations) *evaluations += solution.evaluations;
    const bool better =
        solution.feasible ? (!feasible || solution.g < best) : (!feasible && solution.g < best);
    if (!better) continue;
    feasible = solution.feasible;
    best = solution.g;
    example.g = solution.g;
    example.wrist = ToWristParameters(wrist_options, solution.pose.wrist);
  }
  return feasible;
}

bool RelabelTrainingFrame(FrameSolver& solver, const WristNetworks& labeller,
                          WristNetworkWorkspace& workspace, WristExample& example,
                          int* evaluations) {
  WristParameters start;
  if (!labeller.Predict(example.targets, workspace, &start)) return false;
  const HandPose rest = solver.RestPose(example.targets.hand_position_x_m);
  const FrameSolution solution = SolveTrainingFrom(solver, example.targets, rest, start);
  if (evaluations) *evaluations += solution.evaluations;
  if (!solution.feasible || !(solution.g < example.g)) return false;
  example.g = solution.g;
  example.wrist = ToWristParameters(solver.options(), solution.pose.wrist);
  return true;
}

int RelabelWristExamples(const HandModel& hand, const ViolinModel& violin,
                         const WristExampleOptions& options, const WristNetworks& labeller,
                         std::vector<WristExample>& examples, int* evaluations,
                         const WristProgress& progress) {
  options.Validate();
  const int count = static_cast<int>(examples.size());
  if (count == 0) return 0;
  const int threads = std::min(options.threads, count);
  std::vector<FrameSolver> solvers;
  std::vector<WristNetworkWorkspace> workspaces;
  for (int t = 0; t < threads; ++t) {
    solvers.emplace_back(hand, violin, options.wrist);
    workspaces.push_back(labeller.MakeWorkspace());
  }
  std::vector<char> relabelled(count, 0);
  std::vector<int> counted(count, 0);
  ParallelFor(
      count, threads,
      [&](int k, int worker) {
        relabelled[k] = RelabelTrainingFrame(solvers[worker], labeller, workspaces[worker],
                                             examples[k], &counted[k]);
      },
      progress);
  int changed = 0;
  for (int k = 0; k < count; ++k) {
    changed += relabelled[k];
    if (evaluations) *evaluations += counted[k];
  }
  return changed;
}

WristExampleSet GenerateWristExamples(const HandModel& hand, const ViolinModel& violin,
                                      const WristExampleOptions& options,
                                      const WristProgress& progress) {
  options.Validate();
  std::vector<WristExample> all(options.samples);
  std::vector<char> feasible(options.samples, 0);
  std::vector<int> evaluations(options.samples, 0);
  const int threads = std::min(options.threads, options.samples);
  std::vector<FrameSolver> solvers;
  for (int t = 0; t < threads; ++t) solvers.emplace_back(hand, violin, options.wrist);
  ParallelFor(
      options.samples, threads,
      [&](int i, int worker) {
        WristExample& example = all[i];
        example.targets = SampleWristConfiguration(violin, options, i);
        feasible[i] = SolveTrainingFrame(solvers[worker], options,
                                         StreamSeed(~options.seed, static_cast<std::uint64_t>(i)),
                                         example, &evaluations[i]);
      },
      progress);
  WristExampleSet set;
  set.sampled = options.samples;
  for (int i = 0; i < options.samples; ++i) {
    if (feasible[i]) {
      set.examples.push_back(all[i]);
    } else {
      ++set.infeasible;
    }
  }
  for (int e : evaluations) set.evaluations += e;
  return set;
}

std::vector<TrainingFrameSolve> SolveTrainingFrames(
    const HandModel& hand, const ViolinModel& violin, const WristExampleOptions& options,
    const std::vector<FrameTargets>& targets, const std::vector<std::uint64_t>& seed_indices,
    const std::vector<WristNetworks>& labellers, const WristProgress& progress) {
  options.Validate();
  Require(seed_indices.size() == targets.size(),
          "seed_indices must have one entry per frame (" + std::to_string(targets.size()) +
              "), got " + std::to_string(seed_indices.size()));
  const int count = static_cast<int>(targets.size());
  std::vector<TrainingFrameSolve> out(count);
  if (count == 0) return out;
  const int threads = std::min(options.threads, count);
  std::vector<FrameSolver> solvers;
  // workspaces[t][l]: worker t's for labeller l.
  std::vector<std::vector<WristNetworkWorkspace>> workspaces(threads);
  for (int t = 0; t < threads; ++t) {
    solvers.emplace_back(hand, violin, options.wrist);
    for (const WristNetworks& l : labellers) workspaces[t].push_back(l.MakeWorkspace());
  }
  ParallelFor(
      count, threads,
      [&](int k, int worker) {
        WristExample example;
        example.targets = ExampleTargets(violin, targets[k]);
        int evaluations = 0;
        out[k].feasible = SolveTrainingFrame(solvers[worker], options,
                                             StreamSeed(options.seed, seed_indices[k]), example,
                                             &evaluations);
        for (size_t l = 0; l < labellers.size() && out[k].feasible; ++l) {
          RelabelTrainingFrame(solvers[worker], labellers[l], workspaces[worker][l], example,
                               &evaluations);
        }
        out[k].wrist = example.wrist;
        out[k].g = example.g;
        out[k].evaluations = evaluations;
      },
      progress);
  return out;
}

// ---------------------------------------------------------------------------------------

void WristTrainOptions::Validate() const {
  train.Validate();
  Require(validation_share >= 0.0 && validation_share < 1.0,
          "WristTrainOptions.validation_share must lie in [0, 1), got " +
              std::to_string(validation_share));
  Require(threads >= 1, "WristTrainOptions.threads must be >= 1, got " + std::to_string(threads));
}

WristTrainOptions WristTrainOptions::SingleNetworkTrainOptions() {
  WristTrainOptions options;
  options.train.optimizer = Optimizer::kAdam;
  options.train.learning_rate = 2e-3;
  options.train.batch_size = 128;
  options.train.learning_rate_decay = 0.985;
  options.train.validation_patience = 30;
  return options;
}

WristTrainSummary TrainWristNetworks(WristNetworks& networks,
                                     const std::vector<WristExample>& examples,
                                     const WristTrainOptions& options,
                                     const WristTrainProgress& progress) {
  options.Validate();
  const int count = networks.network_count();
  const bool single = networks.kind() == WristNetworkKind::kSingle;
  WristTrainSummary summary;
  summary.training_examples.assign(count, 0);
  summary.validation_examples.assign(count, 0);
  summary.summaries.resize(count);
  for (const auto& [name, net] : networks.Named()) summary.names.push_back(name);

  // Which examples each network learns from.
  std::vector<std::vector<int>> share(count);
  for (int n = 0; n < static_cast<int>(examples.size()); ++n) {
    const int member = WristNetworkMember(examples[n].targets.pad_constrained);
    if (member < 0) continue;
    if (single) {
      share[0].push_back(n);
    } else {
      share[2 * member].push_back(n);
      share[2 * member + 1].push_back(n);
    }
  }

  ParallelFor(
      count, options.threads,
      [&](int k, int) {
        Mlp& net = networks.network(k);
        std::vector<int> order = share[k];
        if (order.empty()) return;
        DeterministicRandom random(StreamSeed(options.train.seed, static_cast<std::uint64_t>(k)));
        random.Shuffle(order.data(), order.size());
        int held = static_cast<int>(std::floor(options.validation_share * order.size()));
        if (held == static_cast<int>(order.size())) held = 0;
        const int outputs = net.output_size();
        const int output_offset = single || k % 2 == 0 ? 0 : kPositionOutputs;
        const auto build = [&](int begin, int end) {
          Examples set;
          set.count = end - begin;
          set.inputs.resize(static_cast<size_t>(set.count) * net.input_size());
          set.targets.resize(static_cast<size_t>(set.count) * outputs);
          for (int r = begin; r < end; ++r) {
            const WristExample& e = examples[order[r]];
            networks.Inputs(e.targets, e.targets.pad_constrained,
                            &set.inputs[static_cast<size_t>(r - begin) * net.input_size()]);
            const glm::dvec3 anchor = networks.PositionAnchor(e.targets, e.targets.pad_constrained);
            for (int o = 0; o < outputs; ++o) {
              const int parameter = output_offset + o;
              set.targets[static_cast<size_t>(r - begin) * outputs + o] =
                  e.wrist[parameter] - (parameter < kPositionOutputs ? anchor[parameter] : 0.0);
            }
          }
          return set;
        };
        const int training_end = static_cast<int>(order.size()) - held;
        Examples training = build(0, training_end);
        FitScaling(net, training);
        if (single) {
          // Each finger's coordinates over the examples where it is active onto [-1, 1], so
          // that an inactive one (at the centre) reads 0; the flags 0/1 onto -1/1.
          AffineMap map = net.input_map();
          for (int f = 0; f < kFingerCount; ++f) {
            for (int c = 0; c < kCoordinates; ++c) {
              double low = std::numeric_limits<double>::infinity(), high = -low;
              for (int r = 0; r < training_end; ++r) {
                const FrameTargets& t = examples[order[r]].targets;
                if (!t.pad_constrained[f]) continue;
                low = std::min(low, t.target[f][c]);
                high = std::max(high, t.target[f][c]);
              }
              const int i = kCoordinates * f + c;
              if (!(high > low)) {
                map.scale[i] = 1.0;
                map.offset[i] = std::isfinite(low) ? -low : 0.0;
                continue;
              }
              map.scale[i] = 2.0 / (high - low);
              map.offset[i] = -1.0 - map.scale[i] * low;
            }
            map.scale[kCoordinates * kFingerCount + f] = 2.0;
            map.offset[kCoordinates * kFingerCount + f] = -1.0;
          }
          net.set_input_map(map);
          training = build(0, training_end);  // inactive fingers now at their centres
        }
        TrainOptions train = options.train;
        train.seed = StreamSeed(options.train.seed, static_cast<std::uint64_t>(count + k));
        if (held > 0) {
          const Examples validation = build(training_end, static_cast<int>(order.size()));
          summary.summaries[k] = Train(net, training, train, &validation);
        } else {
          train.validation_patience = 0;
          summary.summaries[k] = Train(net, training, train);
        }
        summary.training_examples[k] = training_end;
        summary.validation_examples[k] = held;
      },
      progress);
  return summary;
}

// ---------------------------------------------------------------------------------------

void NetworkWristOptions::Validate() const {
  Require(rest_time_constant_s > 0.0 && std::isfinite(rest_time_constant_s),
          "NetworkWristOptions.rest_time_constant_s must be > 0, got " +
              std::to_string(rest_time_constant_s));
  repair.Validate();
}

WristRepair NetworkWristOptions::DefaultRepair() { return WristRepair::ReachAndPolish(); }

FrameSolution SolveFrameWithNetworks(FrameSolver& solver, const WristNetworks& networks,
                                     WristNetworkWorkspace& workspace,
                                     const NetworkWristOptions& options,
                                     const FrameTargets& targets, const HandPose& previous,
                                     double dt_s, double top_turn_rate_rad_s,
                                     NetworkFrameInfo* info) {
  const WristOptions& wrist_options = solver.options();
  WristParameters p;
  NetworkFrameInfo frame;
  frame.member = WristNetworkMember(targets.pad_constrained);
  frame.predicted = networks.Predict(targets, workspace, &p);
  WristState wrist, networks_wrist;
  if (frame.predicted) {
    wrist = networks_wrist = FromWristParameters(wrist_options, p);
    const glm::dvec3 step = wrist.position - previous.wrist.position;
    const double distance = glm::length(step);
    const double reach = kTopSpeedShare * solver.hand().wrist_top_speed_mps * dt_s;
    if (distance > reach) wrist.position = previous.wrist.position + step * (reach / distance);
    // The turn between the two orientations, the shorter way round.
    const double cosine =
        std::min(1.0, std::abs(glm::dot(previous.wrist.orientation, wrist.orientation)));
    const double turn = 2.0 * std::acos(cosine), most = kTopSpeedShare * top_turn_rate_rad_s * dt_s;
    if (turn > most) {
      wrist.orientation = glm::slerp(previous.wrist.orientation, wrist.orientation, most / turn);
    }
  } else {
    const WristParameters from = ToWristParameters(wrist_options, previous.wrist);
    const WristParameters rest = ToWristParameters(
        wrist_options,
        ReferenceWrist(solver.hand(), solver.violin(), wrist_options, targets.hand_position_x_m));
    wrist = FromWristParameters(
        wrist_options, rest + (from - rest) * std::exp(-dt_s / options.rest_time_constant_s));
  }
  // Each fallback starts from the solver's state as it was before the frame.
  const FrameSolver::Carried before = solver.carried();
  FrameSolution solution =
      solver.SolveWithWrist(targets, previous, dt_s, wrist, options.repair, &frame.reach_steps);
  frame.polished = solution.wrist_summary.evaluations > 0;
  if (!solution.feasible && frame.predicted && options.hold_or_solve_infeasible) {
    const FrameSolver::Carried after = solver.carried();
    int evaluations = solution.evaluations;
    const WristRepair steps_only = options.repair.ReachOnly();
    int held_steps = 0;
    solver.Restore(before);
    FrameSolution fallback =
        solver.SolveWithWrist(targets, previous, dt_s, previous.wrist, steps_only, &held_steps);
    evaluations += fallback.evaluations;
    if (fallback.feasible) {
      frame.held = true;
      frame.polished = false;
      frame.reach_steps = held_steps;
    } else {
      solver.Restore(before);
      fallback = solver.Solve(targets, previous, dt_s);
      evaluations += fallback.evaluations;
      frame.polished |= fallback.feasible;
    }
    if (!fallback.feasible) {
      // The last resort, from the networks' own wrist: the shift term's pull toward the
      // frame before can hold every search above in a collision while a feasible wrist lies
      // centimetres away, near the networks' answer.
      solver.Restore(before);
      fallback = solver.SolveWithoutShift(targets, previous, dt_s, networks_wrist, options.repair);
      evaluations += fallback.evaluations;
      frame.polished |= fallback.feasible;
    }
    if (fallback.feasible) {
      solution = fallback;
    } else {
      solver.Restore(after);
    }
    solution.evaluations = evaluations;
  }
  if (info) *info = frame;
  return solution;
}

// ---------------------------------------------------------------------------------------

ConstrainedFrames FramesWithConstrainedFinger(const HandModel& hand, const ViolinModel& violin,
                                              const std::vector<FingeredNote>& notes,
                                              int frame_count, double fps,
                                              const TimelineOptions& timeline_options) {
  Require(fps > 0.0 && std::isfinite(fps), "fps must be > 0, got " + std::to_string(fps));
  Require(frame_count >= 0, "frame_count must be >= 0, got " + std::to_string(frame_count));
  const Timeline timeline = BuildTimeline(violin, hand, notes, timeline_options, fps);
  // The synthesis's frame times (synthesis.cpp), to the last bit.
  const double dt = 1.0 / fps;
  ConstrainedFrames out;
  for (int n = 0; n < frame_count; ++n) {
    FrameTargets t = timeline.TargetsAt(n * dt);
    if (WristNetworkMember(t.pad_constrained) < 0) continue;
    out.frames.push_back(n);
    out.targets.push_back(t);
  }
  return out;
}

std::vector<NetworkWristComparison> CompareNetworkWrists(
    const HandModel& hand, const ViolinModel& violin, const std::vector<FingeredNote>& notes,
    const std::vector<HandPose>& poses, double fps, const TimelineOptions& timeline_options,
    const WristOptions& wrist, const WristNetworks& networks, const WristExampleOptions& training,
    const std::vector<WristNetworks>& labellers, const WristProgress& progress) {
  training.Validate();
  const ConstrainedFrames constrained = FramesWithConstrainedFinger(
      hand, violin, notes, static_cast<int>(poses.size()), fps, timeline_options);
  const std::vector<int>& frames = constrained.frames;
  const std::vector<FrameTargets>& targets = constrained.targets;
  const double dt = 1.0 / fps;
  std::vector<NetworkWristComparison> out(frames.size());
  FrameSolver optimisation(hand, violin, wrist);
  FrameSolver trainer(hand, violin, training.wrist);
  WristNetworkWorkspace workspace = networks.MakeWorkspace();
  std::vector<WristNetworkWorkspace> labeller_workspaces;
  for (const WristNetworks& l : labellers) labeller_workspaces.push_back(l.MakeWorkspace());
  for (size_t k = 0; k < frames.size(); ++k) {
    const int n = frames[k];
    const FrameTargets& t = targets[k];
    NetworkWristComparison& c = out[k];
    c.frame = n;
    c.member = WristNetworkMember(t.pad_constrained);
    c.optimised = ToWristParameters(wrist, poses[n].wrist);
    networks.Predict(t, workspace, &c.predicted);
    // The training-mode wrist of `targets` from four starts (into `four_starts` if given),
    // then relabelled, in the optimisation mode's parameters.
    const auto label = [&](const FrameTargets& targets, bool* feasible,
                           WristParameters* four_starts) {
      WristExample example;
      example.targets = targets;
      *feasible = SolveTrainingFrame(trainer, training, StreamSeed(training.seed, n), example);
      if (four_starts) {
        *four_starts = ToWristParameters(wrist, FromWristParameters(training.wrist, example.wrist));
      }
      for (size_t l = 0; l < labellers.size() && *feasible; ++l) {
        RelabelTrainingFrame(trainer, labellers[l], labeller_workspaces[l], example);
      }
      return ToWristParameters(wrist, FromWristParameters(training.wrist, example.wrist));
    };
    c.relabelled = label(ExampleTargets(violin, t), &c.training_feasible, &c.training);
    FrameTargets whole_frame = t;
    whole_frame.hand_position_x_m = ImpliedHandPosition(violin, t);
    c.relabelled_whole_frame = label(whole_frame, &c.whole_frame_feasible, nullptr);
    const HandPose& previous = poses[n > 0 ? n - 1 : 0];
    optimisation.BeginFrame(t, previous, dt);
    c.g_optimised = optimisation.EvaluateG(c.optimised, &c.terms_optimised);
    c.g_predicted = optimisation.EvaluateG(c.predicted, &c.terms_predicted);
    const FrameSolution at =
        optimisation.SolveWithWrist(t, previous, dt, FromWristParameters(wrist, c.predicted));
    c.feasible = at.feasible;
    const WristRepair steps_only = NetworkWristOptions::DefaultRepair().ReachOnly();
    const FrameSolution stepped = optimisation.SolveWithWrist(
        t, previous, dt, FromWristParameters(wrist, c.predicted), steps_only);
    c.reaches = c.reaches_after_steps = true;
    for (int f = 0; f < kFingerCount; ++f) {
      if (t.pad_constrained[f]) {
        c.reaches &= glm::distance(at.pad_point[f], t.target[f]) <= wrist.feasible_residual_m;
        c.reaches_after_steps &=
            glm::distance(stepped.pad_point[f], t.target[f]) <= wrist.feasible_residual_m;
      }
    }
    if (progress) progress(static_cast<int>(k) + 1, static_cast<int>(frames.size()));
  }
  return out;
}

}  // namespace violinhand

#include "violinhand/motion/synthesis.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace violinhand {
namespace {

// An approach is planned at this share of the top speeds, so that the frames solved again
// on the way, which keep near the plan but not on it, stay within them.
constexpr double kApproachSpeedShare = 0.9;
// Shares of the way at the top speeds that NN mode tries, farthest first, toward a wrist it
// cannot reach in one frame.
constexpr double kTowardShares[] = {1.0, 0.75, 0.5, 0.25, 0.0};
// An approach runs over the fewest frames at the top speeds, or this many times more.
constexpr int kApproachLengthenings[] = {1, 2, 4, 8};
// Rounds of aiming the thumb at the neck point nearest to where its pad got.
constexpr int kThumbRounds = 4;
// Frames between two calls of the progress callback.
constexpr int kProgressEvery = 32;
// The wrist has settled when a further solve of the first frame moves it less than this.
constexpr double kSettled_m = 1e-6;

// How far apart two wrist states are: distance of the positions, angle between orientations.
struct WristMove {
  double distance_m = 0.0;
  double turn_rad = 0.0;
};
WristMove MoveBetween(const WristState& a, const WristState& b) {
  const double cosine = std::min(1.0, std::abs(glm::dot(a.orientation, b.orientation)));
  return {glm::length(b.position - a.position), 2.0 * std::acos(cosine)};
}

// Pad of `digit` at free angles `angles` for a wrist, violin frame.
glm::dvec3 DigitPad(const DigitModel& digit, const WristState& wrist,
                    const std::array<double, 3>& angles) {
  return wrist.position +
         wrist.orientation *
             (digit.base_position + digit.base_orientation * DigitPadInBase(digit, angles));
}

// Minimum of f over [lo, hi] by golden-section search (f with one minimum there); returns
// the argument.
template <typename F>
double GoldenSection(double lo, double hi, double tolerance, const F& f) {
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = hi - ratio * (hi - lo), b = lo + ratio * (hi - lo);
  double fa = f(a), fb = f(b);
  while (hi - lo > tolerance) {
    if (fa < fb) {
      hi = b;
      b = a;
      fb = fa;
      a = hi - ratio * (hi - lo);
      fa = f(a);
    } else {
      lo = a;
      a = b;
      fa = fb;
      b = lo + ratio * (hi - lo);
      fb = f(b);
    }
  }
  return 0.5 * (lo + hi);
}

// Point of the neck's surface nearest to `point` with x in [x_lo, x_hi]: round each cross
// section (G-side edge 0 .. E-side edge pi) and along x, the distance has one minimum.
glm::dvec3 NearestNeckPoint(const ViolinModel& violin, double x_lo, double x_hi,
                            const glm::dvec3& point) {
  const auto on_section = [&](double x) {
    const double angle = GoldenSection(0.0, M_PI, 1e-6, [&](double a) {
      return glm::length(NeckSurfacePoint(violin, x, a) - point);
    });
    return NeckSurfacePoint(violin, x, angle);
  };
  if (x_hi <= x_lo) return on_section(x_lo);
  return on_section(GoldenSection(x_lo, x_hi, 1e-6,
                                  [&](double x) { return glm::length(on_section(x) - point); }));
}

// Whether every pad that must be on the string is within `tolerance_m` of its target.
bool StopsReached(const FrameTargets& targets, const std::array<glm::dvec3, kFingerCount>& pads,
                  double tolerance_m) {
  for (int f = 0; f < kFingerCount; ++f) {
    if (targets.pad_constrained[f] && glm::length(pads[f] - targets.target[f]) > tolerance_m) {
      return false;
    }
  }
  return true;
}

// The first frame at or before `last` whose targets differ between two timelines, or
// last + 1 when none does.
int FirstDifference(const Timeline& a, const Timeline& b, double fps, int last) {
  for (int n = 0; n <= last; ++n) {
    const FrameTargets ta = a.TargetsAt(n / fps), tb = b.TargetsAt(n / fps);
    if (std::abs(ta.hand_position_x_m - tb.hand_position_x_m) > 1e-12 ||
        ta.open_string_sounding != tb.open_string_sounding) {
      return n;
    }
    for (int f = 0; f < kFingerCount; ++f) {
      if (ta.state[f] != tb.state[f] || ta.string[f] != tb.string[f] ||
          glm::length(ta.target[f] - tb.target[f]) > 1e-12) {
        return n;
      }
    }
  }
  return last + 1;
}

void ResizeFrames(Performance& p, int frames) {
  p.time_s.resize(frames);
  p.poses.resize(frames);
  p.fingertip_positions.resize(frames);
  p.finger_states.resize(frames);
  p.finger_notes.resize(frames);
  p.thumb_positions.resize(frames);
  p.bow.resize(frames);
  p.g_terms.resize(frames);
  p.evaluations.resize(frames);
  p.iterations.resize(frames);
  p.feasible.resize(frames);
  p.thumb_residual_m.resize(frames);
  p.wrist_source.resize(frames);
}

}  // namespace

void SynthesisOptions::Validate() const {
  if (!(fps > 0.0 && fps <= 1000.0)) {
    throw std::invalid_argument("fps must lie in (0, 1000], got " + std::to_string(fps));
  }
  if (!(thumb_between_fingers >= 0.0 && thumb_between_fingers <= 1.0)) {
    throw std::invalid_argument("SynthesisOptions.thumb_between_fingers must lie in [0, 1], got " +
                                std::to_string(thumb_between_fingers));
  }
  if (!(thumb_slide_m >= 0.0) || !std::isfinite(thumb_slide_m)) {
    throw std::invalid_argument("SynthesisOptions.thumb_slide_m must be >= 0, got " +
                                std::to_string(thumb_slide_m));
  }
  if (!(wrist_top_turn_rate_rad_s > 0.0) || !std::isfinite(wrist_top_turn_rate_rad_s)) {
    throw std::invalid_argument("SynthesisOptions.wrist_top_turn_rate_rad_s must be > 0, got " +
                                std::to_string(wrist_top_turn_rate_rad_s));
  }
  if (settle_frames < 0 || max_refingerings < 0) {
    throw std::invalid_argument("SynthesisOptions.settle_frames and max_refingerings must be >= 0");
  }
  timeline.Validate();
  bow.Validate();
  wrist.Validate();
  networks.Validate();
  thumb_ik.Validate();
}

ThumbPlacement PlaceThumb(const HandModel& hand, const ViolinModel& violin,
                          const SynthesisOptions& options, const WristState& wrist,
                          double hand_position_x_m, const std::array<double, 3>& free_angles) {
  const double first = FingerStopX(violin, hand_position_x_m, kIndex);
  const double second = FingerStopX(violin, hand_position_x_m, kMiddle);
  const double x = first + options.thumb_between_fingers * (second - first);
  const DigitModel& thumb = hand.digits[kThumb];
  ThumbPlacement placement;
  placement.free_angles = free_angles;
  glm::dvec3 aim = DigitPad(thumb, wrist, RelaxedAngles(thumb));
  for (int round = 0; round < kThumbRounds; ++round) {
    // First opposite the fingers; then, if the thumb falls short, wherever along its stretch
    // of the neck it gets nearest.
    const double slide = round == 0 ? 0.0 : options.thumb_slide_m;
    placement.target = NearestNeckPoint(violin, x - slide, x + slide, aim);
    SolveFingerIk(hand, wrist, kThumb, placement.target, options.thumb_ik, placement.free_angles);
    placement.pad = DigitPad(thumb, wrist, placement.free_angles);
    placement.residual_m = glm::length(placement.pad - placement.target);
    if (placement.residual_m <= options.wrist.feasible_residual_m) break;
    aim = placement.pad;
  }
  return placement;
}

Refingering SearchRefingering(const FingeringModel& model, std::vector<FingeringNote> score) {
  struct Search {
    FingeringModel model;
    std::vector<FingeringNote> score;
    std::vector<ForbiddenPlacement> forbidden;
  };
  auto search = std::make_shared<Search>(Search{model, std::move(score), {}});
  return [search](int note, std::vector<FingeredNote>& notes) {
    if (note < 0 || note >= static_cast<int>(notes.size()) ||
        notes.size() != search->score.size()) {
      throw std::out_of_range("refingering: note " + std::to_string(note) + " of " +
                              std::to_string(notes.size()) + " notes, score of " +
                              std::to_string(search->score.size()));
    }
    const FingeredNote& n = notes[note];
    search->forbidden.push_back({note, {n.string, n.finger, n.position}});
    const FingeringGraph graph(search->model, search->score, search->forbidden);
    if (!graph.feasible()) return false;
    FingeringSummary summary;
    const Fingering fingering = SolveBestFirst(graph, &summary);
    if (summary.status != FingeringStatus::kOptimal) return false;
    for (size_t j = 0; j < notes.size(); ++j) {
      notes[j].string = fingering.string[j];
      notes[j].finger = fingering.finger[j];
      notes[j].position = fingering.position[j];
      notes[j].hand_frame = fingering.frame[j];
    }
    return true;
  };
}

Performance Synthesize(const HandModel& hand, const ViolinModel& violin,
                       std::vector<FingeredNote> notes, const SynthesisOptions& options,
                       const Refingering& refingering, const SynthesisProgress& progress,
                       const WristNetworks* networks) {
  options.Validate();
  if (notes.empty()) throw std::invalid_argument("notes must not be empty");
  const std::vector<FingeredNote> first_fingering = notes;
  const double fps = options.fps, dt = 1.0 / fps;
  Timeline timeline = BuildTimeline(violin, hand, notes, options.timeline, fps);
  int frames = timeline.FrameCount(fps);

  Performance p;
  p.fps = fps;
  ResizeFrames(p, frames);
  FrameSolver solver(hand, violin, options.wrist);
  const DigitModel& thumb = hand.digits[kThumb];
  // A frame's solve in the mode asked for, and where its wrist came from.
  WristNetworkWorkspace workspace;
  if (networks) workspace = networks->MakeWorkspace();
  const auto solve = [&](const FrameTargets& targets, const HandPose& previous,
                         WristSource* source) {
    if (!networks) {
      *source = WristSource::kOptimised;
      return solver.Solve(targets, previous, dt);
    }
    NetworkFrameInfo info;
    FrameSolution solution =
        SolveFrameWithNetworks(solver, *networks, workspace, options.networks, targets, previous,
                               dt, options.wrist_top_turn_rate_rad_s, &info);
    if (!info.predicted) {
      *source = WristSource::kRestDrift;
    } else if (info.polished) {
      *source = WristSource::kPolished;
    } else if (info.held || info.reach_steps > 0) {
      *source = WristSource::kReached;
    } else {
      *source = WristSource::kNetworks;
    }
    return solution;
  };

  // The hand starts settled in the first frame's pose.
  const FrameTargets start = timeline.TargetsAt(0.0);
  HandPose previous = solver.RestPose(start.hand_position_x_m);
  for (int k = 0; k < options.settle_frames; ++k) {
    WristSource source;
    const HandPose settled = solve(start, previous, &source).pose;
    const double moved = glm::length(settled.wrist.position - previous.wrist.position);
    previous = settled;
    if (moved < kSettled_m) break;
  }
  solver.Reset();

  // Each frame's targets, kept for the frames a jump of the wrist makes the driver redo.
  std::vector<FrameTargets> frame_targets(frames);
  // Stores the solved frame n with the thumb placed on the neck.
  const auto record = [&](int n, const FrameTargets& targets, FrameSolution& solution,
                          WristSource source) {
    HandPose& pose = solution.pose;
    const ThumbPlacement thumb_placement =
        PlaceThumb(hand, violin, options, pose.wrist, targets.hand_position_x_m,
                   {pose.angles[kThumb][0], pose.angles[kThumb][1], pose.angles[kThumb][2]});
    pose.angles[kThumb] = CoupledAngles(thumb, thumb_placement.free_angles);
    frame_targets[n] = targets;
    p.time_s[n] = targets.time_s;
    p.poses[n] = pose;
    p.fingertip_positions[n] = solution.pad_point;
    p.finger_states[n] = targets.state;
    p.finger_notes[n] = targets.note;
    p.thumb_positions[n] = thumb_placement.pad;
    p.thumb_residual_m[n] = thumb_placement.residual_m;
    p.g_terms[n] = solution.g_terms;
    p.evaluations[n] = solution.evaluations;
    p.iterations[n] = solution.wrist_summary.iterations;
    p.feasible[n] = solution.feasible ? 1 : 0;
    p.wrist_source[n] = source;
  };
  // How far beyond the top speeds the wrist moves from one frame to the next: 1 at them.
  const auto overspeed = [&](const WristState& from, const WristState& to) {
    const WristMove move = MoveBetween(from, to);
    return std::max(move.distance_m / (hand.wrist_top_speed_mps * dt),
                    move.turn_rad / (options.wrist_top_turn_rate_rad_s * dt));
  };
  // The wrist moves no faster than the hand can: when the solved wrist lies further from the
  // last one than the top speeds allow, the hand sets off in time instead: the frames before
  // it are solved again with the wrist on its way there, a little below the top speeds.
  // Kept only if it makes the fastest step of those frames slower and leaves every frame as
  // feasible as it was, with every stop it reached (an infeasible frame may have reached its
  // stops, a finger in the air touching another). `optimise`: a frame on the way that the
  // wrist there leaves infeasible is optimised again (the optimisation mode's way).
  const auto approach = [&](int n, int lengthen, bool optimise, FrameSolution& solution,
                            WristSource& source) -> bool {
    // Nothing to set off for unless the stops are reached there (a finger in the air may
    // still touch another: the frame before may avoid that no better).
    const double on_stop_m = options.wrist.feasible_residual_m;
    if (!StopsReached(frame_targets[n], solution.pad_point, on_stop_m)) return false;
    const WristState to = solution.pose.wrist;
    const double jump = overspeed(p.poses[n - 1].wrist, to);
    if (jump <= 1.0) return false;
    // The fewest frames over which the wrist gets there from where it was, times `lengthen`.
    int steps = 2;
    while (steps < n && overspeed(p.poses[n - steps].wrist, to) > kApproachSpeedShare * steps) {
      ++steps;
    }
    const int base = std::max(0, n - lengthen * steps);
    double worst_before = jump;
    for (int j = base + 1; j < n; ++j) {
      worst_before = std::max(worst_before, overspeed(p.poses[j - 1].wrist, p.poses[j].wrist));
    }
    const WristState start = p.poses[base].wrist;
    // An approach that is not kept leaves the solver as frame n's own solve left it.
    const FrameSolver::Carried carried = solver.carried();
    const auto drop = [&] {
      solver.Restore(carried);
      return false;
    };
    std::vector<FrameSolution> redone;
    HandPose before = p.poses[base];
    double worst_after = 0.0;
    // NN mode moves a wrist on the way that misses the stops onto them, as its networks'.
    WristRepair on_the_way;
    if (networks) {
      on_the_way = options.networks.repair.ReachOnly();
    }
    for (int j = base + 1; j <= n; ++j) {
      // The wrist on the way (for the frame itself: the wrist it was solved with); where
      // the fingers cannot follow that wrist, the frame is optimised again with its
      // wrist-shift term anchored there.
      const double u = static_cast<double>(j - base) / (n - base);
      HandPose anchor = before;
      anchor.wrist.position = start.position + u * (to.position - start.position);
      anchor.wrist.orientation = glm::slerp(start.orientation, to.orientation, u);
      const bool was_feasible = j < n ? p.feasible[j] != 0 : solution.feasible;
      const bool reached = j == n || StopsReached(frame_targets[j], p.fingertip_positions[j],
                                                  on_stop_m);
      redone.push_back(
          solver.SolveWithWrist(frame_targets[j], before, dt, anchor.wrist, on_the_way));
      // (Without: one the reach steps leave infeasible ends the approach if it was feasible
      // before, else stays as they leave it.)
      if (!redone.back().feasible && optimise) {
        redone.back() = solver.Solve(frame_targets[j], anchor, dt);
      }
      if ((was_feasible && !redone.back().feasible) ||
          (reached && !StopsReached(frame_targets[j], redone.back().pad_point, on_stop_m))) {
        return drop();
      }
      worst_after = std::max(worst_after, overspeed(before.wrist, redone.back().pose.wrist));
      // Longer approaches are tried too (below), so each must get within the top speeds.
      if (worst_after >= worst_before || worst_after > 1.0) return drop();
      before = redone.back().pose;
    }
    for (int j = base + 1; j < n; ++j) {
      record(j, frame_targets[j], redone[j - base - 1], WristSource::kApproaching);
    }
    solution = redone.back();
    source = WristSource::kApproaching;
    ++p.approached_jumps;
    return true;
  };

  for (int n = 0; n < frames;) {
    const double t = n * dt;
    FrameTargets targets = timeline.TargetsAt(t);
    if (n > 0) {
      // Flights start from where the fingertips really are.
      bool replanned = false;
      for (int f = 0; f < kFingerCount; ++f) {
        if (!targets.pad_constrained[f]) {
          replanned |= timeline.FollowFingertip(f, t, p.fingertip_positions[n - 1][f],
                                                (n - 1) * dt);
        }
      }
      if (replanned) targets = timeline.TargetsAt(t);
    }
    WristSource source;
    FrameSolution solution = solve(targets, previous, &source);

    // A finger on the string that cannot reach its stop is the fingering's to change. A
    // collision is not: in these frames it comes from a finger in the air next to a pressing
    // one, which another fingering does not cure, only moves elsewhere.
    int unreachable = -1;
    for (int f = 0; f < kFingerCount && !solution.feasible; ++f) {
      if (targets.pad_constrained[f] && targets.note[f] >= 0 &&
          glm::length(solution.pad_point[f] - targets.target[f]) >
              options.wrist.feasible_residual_m) {
        unreachable = f;
        break;
      }
    }
    if (unreachable >= 0 && refingering && p.refingerings < options.max_refingerings) {
      std::vector<FingeredNote> candidate = notes;
      if (refingering(targets.note[unreachable], candidate)) {
        ++p.refingerings;
        Timeline replanned = BuildTimeline(violin, hand, candidate, options.timeline, fps);
        const int redo = FirstDifference(timeline, replanned, fps, n);
        notes = std::move(candidate);
        timeline = std::move(replanned);
        frames = timeline.FrameCount(fps);
        ResizeFrames(p, frames);
        frame_targets.resize(frames);
        if (redo <= n) {
          // Redo the frames the new fingering changed, from the last one it kept.
          n = redo;
          previous =
              n > 0 ? p.poses[n - 1] : solver.RestPose(timeline.TargetsAt(0.0).hand_position_x_m);
          solver.Reset();
          continue;
        }
      }
    }
    frame_targets[n] = targets;
    // The hand sets off over the fewest frames that get it there in time, or over more;
    // not when it is on its way as fast as it can already (the frames before found no
    // approach).
    for (const int lengthen : kApproachLengthenings) {
      if (n == 0 || p.wrist_source[n - 1] == WristSource::kSpeedLimited ||
          approach(n, lengthen, !networks, solution, source)) {
        break;
      }
    }
    // Where the frame's wrist still lies beyond the top speeds (NN mode: the polish of the
    // networks' wrist, the networks having led the hand to a pose from which the stop lies
    // far; the optimisation mode: its own answer), and no approach from the frames before
    // gets there, the hand goes toward it no faster than it can: as far as leaves the frame
    // feasible; where no share does, as far as leaves it feasible once the reach steps move
    // the hand onto the stops within the top speeds (on the first violin part of K. 458/i at
    // 60 fps 12 infeasible frames instead of 22 in NN mode; in the optimisation mode a random
    // melody at 20 fps turned the wrist 0.27 rad a frame toward a chord, the index 2 mm off
    // its stop on the straight way); in NN mode, where none does either, to the optimiser's
    // answer, setting off in time where that lies beyond the top speeds too (3 instead of
    // 12); where that fails, as far as the sounding fingers keep their stops without a
    // collision, else as far as they keep their stops, or all the way when none does (the
    // optimisation mode: a finger that then misses its sounding stop arrives late).
    // (Feasibility first: with networks retrained by today's recipe, K. 155/i bars 1-16 at
    // 60 fps, the farthest share that kept the sounding index and middle fingers on their
    // stops pressed their bones 1-4 mm apart, where a shorter step kept them apart;
    // collisions next: on the whole part, frame 12473, half a step kept the stops but
    // pressed bone on bone, no step kept them apart.)
    const double jump = n > 0 ? overspeed(p.poses[n - 1].wrist, solution.pose.wrist) : 0.0;
    if (jump > 1.0) {
      const WristState from = p.poses[n - 1].wrist, to = solution.pose.wrist;
      // Each share is tried from the solver's state as frame n's own solve left it.
      const FrameSolver::Carried carried = solver.carried();
      const auto toward = [&](double share, const WristRepair& repair) {
        solver.Restore(carried);
        const double u = share * kApproachSpeedShare / jump;
        WristState wrist;
        wrist.position = from.position + u * (to.position - from.position);
        wrist.orientation = glm::slerp(from.orientation, to.orientation, u);
        return solver.SolveWithWrist(targets, previous, dt, wrist, repair);
      };
      const auto sounding_on_stops = [&](const FrameSolution& s) {
        for (int f = 0; f < kFingerCount; ++f) {
          if (targets.state[f] == FingerState::kSound &&
              glm::length(s.pad_point[f] - targets.target[f]) >
                  options.wrist.feasible_residual_m) {
            return false;
          }
        }
        return true;
      };
      // The best infeasible share so far: 2 sounding fingers on their stops without a
      // collision, 1 on their stops, 0 neither. With no finger sounding there is no stop to
      // keep, and the whole share stays the fallback: a shorter one, chosen for a collision
      // it avoids, holds the hand back from stops it is late for already (a random melody's
      // leap of 17 cm in 0.75 s, the hand held still as its fingers pushed toward them).
      const bool sounding = std::any_of(targets.state.begin(), targets.state.end(),
                                        [](FingerState s) { return s == FingerState::kSound; });
      double fallback = kTowardShares[0];
      int fallback_rank = 0;
      for (const double share : kTowardShares) {
        solution = toward(share, WristRepair());
        if (solution.feasible) break;
        if (!sounding) continue;
        const int rank = sounding_on_stops(solution) ? (solution.collision ? 1 : 2) : 0;
        if (rank > fallback_rank) {
          fallback_rank = rank;
          fallback = share;
        }
      }
      // No share feasible as it is: each moved onto the stops by the reach steps, where the
      // hand stays within its top speeds.
      const WristRepair reach = options.networks.repair.ReachOnly();
      for (const double share : kTowardShares) {
        if (solution.feasible) break;
        const FrameSolution reached = toward(share, reach);
        if (reached.feasible && overspeed(from, reached.pose.wrist) <= kApproachSpeedShare) {
          solution = reached;
        }
      }
      // Nor that, in NN mode: the optimisation mode's answer for the frame, whose shift term
      // holds the wrist near the frame before's, a minimum of G nearer the hand than the
      // networks'; if that too lies beyond the top speeds, the hand sets off for it in time,
      // the frames on the way optimised where their wrist leaves them infeasible. (A random
      // melody at 20 fps, the index landing on the string the ring finger left: the hand went
      // 32 mm toward the networks' wrist for the two and stayed infeasible; the optimiser's
      // lay 1.2 times as far as the hand goes in a frame, no wrist on the way there was
      // feasible in that frame, and setting off a frame earlier was.)
      if (networks && !solution.feasible) {
        solver.Restore(carried);
        FrameSolution solved = solver.Solve(targets, previous, dt);
        if (solved.feasible && overspeed(from, solved.pose.wrist) <= kApproachSpeedShare) {
          solution = solved;
        }
        for (const int lengthen : kApproachLengthenings) {
          if (solution.feasible || !solved.feasible) break;
          if (approach(n, lengthen, true, solved, source)) solution = solved;
        }
      }
      if (!solution.feasible) solution = toward(fallback, WristRepair());
      source = networks ? WristSource::kApproaching : WristSource::kSpeedLimited;
    }
    record(n, targets, solution, source);
    previous = p.poses[n];
    ++n;
    if (progress && (n % kProgressEvery == 0 || n == frames)) progress(n, frames);
  }

  // The bow follows the final fingering's strings.
  const Bowing bowing = PlanBowing(violin, notes, options.bow);
  for (int n = 0; n < frames; ++n) p.bow[n] = bowing.At(violin, p.time_s[n]);
  for (size_t j = 0; j < notes.size(); ++j) {
    const FingeredNote &a = first_fingering[j], &b = notes[j];
    if (a.string != b.string || a.finger != b.finger || a.position != b.position)
      ++p.refingered_notes;
  }
  for (char feasible : p.feasible) p.infeasible_frames += feasible ? 0 : 1;
  // Late: a sounding finger off its stop where the hand was held to its top speeds.
  p.late.assign(notes.size(), 0);
  for (int n = 0; n < frames; ++n) {
    if (p.wrist_source[n] != WristSource::kSpeedLimited) continue;
    const FrameTargets& targets = frame_targets[n];
    for (int f = 0; f < kFingerCount; ++f) {
      if (targets.state[f] == FingerState::kSound && targets.note[f] >= 0 &&
          glm::length(p.fingertip_positions[n][f] - targets.target[f]) >
              options.wrist.feasible_residual_m) {
        p.late[targets.note[f]] = 1;
      }
    }
  }
  for (char is_late : p.late) p.late_arrivals += is_late;
  p.notes = std::move(notes);
  return p;
}

}  // namespace violinhand

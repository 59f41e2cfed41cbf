#include "violinhand/fingering.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace violinhand {
namespace {

FingeringModel AdultModel() { return FingeringModel::From(HandModel::Adult(), ViolinModel()); }

// Random note sequences a violinist could meet: melodic steps and leaps over the whole
// range, rests, tempo from fast to slow, loud and soft, now and then a double stop (two
// notes a third to an octave apart) or a chord of three or four notes.
std::vector<FingeringNote> RandomNotes(std::mt19937& rng, int count) {
  std::uniform_int_distribution<int> interval(-7, 7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double durations[] = {0.08, 0.15, 0.3, 0.6, 1.2};
  std::vector<FingeringNote> notes;
  int pitch = 62 + static_cast<int>(unit(rng) * 20);
  double onset = 0.0;
  int chord = 0;
  while (static_cast<int>(notes.size()) < count) {
    pitch = std::clamp(pitch + interval(rng), 55, 96);
    const double duration = durations[static_cast<int>(unit(rng) * 5)];
    const double velocity = unit(rng);
    const double kind = unit(rng);
    if (kind < 0.1 && pitch + 9 <= 96 && static_cast<int>(notes.size()) + 2 <= count) {
      const int upper = pitch + 3 + static_cast<int>(unit(rng) * 7);
      notes.push_back({upper, onset, duration, velocity, chord});
      notes.push_back({pitch, onset, duration, velocity, chord});
      ++chord;
    } else if (kind < 0.13 && pitch >= 57 && pitch <= 70 &&
               static_cast<int>(notes.size()) + 3 <= count) {
      // A fifth and an octave: from A3 up the octave reaches the string two above.
      for (int p : {pitch, pitch + 7, pitch + 12})
        notes.push_back({p, onset, duration, velocity, chord});
      ++chord;
    } else if (kind < 0.16 && static_cast<int>(notes.size()) + 4 <= count) {
      // Three or four notes on consecutive strings as a hand holds them in first position:
      // each string open or stopped near the place of a finger of its own (semitones up the
      // string: first finger 1-2, second 3-4, third 4-5, fourth 6), now and then at the
      // stop of the string below (a fifth, one finger across both); in any order.
      const int size = unit(rng) < 0.5 ? 3 : 4;
      const int lowest = static_cast<int>(unit(rng) * (kStringCount - size + 1));
      const int finger_place[] = {1, 3, 4, 6};
      std::vector<int> fingers = {1, 2, 3, 4};
      std::shuffle(fingers.begin(), fingers.end(), rng);
      std::vector<int> pitches;
      int stop = 0, next_finger = 0;
      for (int s = lowest; s < lowest + size; ++s) {
        const double shape = unit(rng);
        if (shape < 0.25) {
          stop = 0;
        } else if (!(stop > 0 && shape < 0.4)) {
          stop = std::min(6, finger_place[fingers[next_finger++] - 1] + (unit(rng) < 0.5));
        }
        pitches.push_back(ViolinModel().open_pitch_midi[s] + stop);
      }
      std::shuffle(pitches.begin(), pitches.end(), rng);
      for (int p : pitches) notes.push_back({p, onset, duration, velocity, chord});
      ++chord;
    } else {
      notes.push_back({pitch, onset, duration, velocity});
    }
    onset += duration + (unit(rng) < 0.1 ? 0.3 : 0.0);
  }
  return notes;
}

int OpenPitch(int string) { return ViolinModel().open_pitch_midi[string]; }

// Whether `finger` on `string` with the hand in `frame` sounds `pitch`: an open string its
// own pitch; a stopped note a stop the finger reaches from its natural place in the frame
// (HandSpan's rules, from the violin's stop formula).
bool SoundsPitch(const FingeringModel& model, int pitch, int string, int finger, int frame) {
  const int semitones = pitch - OpenPitch(string);
  if (finger == kOpenString) return semitones == 0;
  if (semitones < 1 || semitones > HighestSemitone(model.violin) || frame < 1) return false;
  const double scale = (StopDistance(model.violin, frame + 1) - StopDistance(model.violin, frame)) /
                       (StopDistance(model.violin, 3) - StopDistance(model.violin, 2));
  const double offset = StopDistance(model.violin, semitones) - StopDistance(model.violin, frame) -
                        scale * model.span.natural_m[finger - 1];
  const double opening = finger == 1 ? -offset : offset;
  return opening <= model.span.OpeningMax(finger) + 1e-12 &&
         -opening <= model.span.ClosingMax(finger, scale) + 1e-12;
}

// Whether every chord is fingered as a hand can hold it: lowest note first on strings rising
// one at a time, every stopped note in one frame, no finger on two notes but one across two
// neighbouring strings at the same stop (a fifth). Written from the violinist's rule, not
// from the graph's.
bool ChordsArePlayable(const std::vector<FingeringNote>& notes, const Fingering& f) {
  for (size_t start = 0, end = 0; start < notes.size(); start = end) {
    end = start + 1;
    while (notes[start].chord >= 0 && end < notes.size() && notes[end].chord == notes[start].chord)
      ++end;
    std::vector<int> members;
    for (size_t i = start; i < end; ++i) members.push_back(static_cast<int>(i));
    std::sort(members.begin(), members.end(),
              [&](int a, int b) { return notes[a].pitch_midi < notes[b].pitch_midi; });
    int frame = -1;
    for (size_t i = 0; i < members.size(); ++i) {
      const int a = members[i];
      if (i > 0 && f.string[a] != f.string[members[i - 1]] + 1) return false;
      if (f.finger[a] == kOpenString) continue;
      if (frame >= 0 && f.frame[a] != frame) return false;
      frame = f.frame[a];
      for (size_t j = i + 1; j < members.size(); ++j) {
        const int b = members[j];
        if (f.finger[b] != f.finger[a]) continue;
        const bool fifth = j == i + 1 && notes[b].pitch_midi - OpenPitch(f.string[b]) ==
                                             notes[a].pitch_midi - OpenPitch(f.string[a]);
        if (!fifth) return false;
      }
    }
  }
  return true;
}

// Every path through the graph, by enumeration: total cost and the candidates.
void EnumeratePaths(const FingeringGraph& graph,
                    const std::function<void(const std::vector<int>&, double)>& visit) {
  std::vector<int> path(graph.note_count());
  std::function<void(int, double)> extend = [&](int k, double cost) {
    if (k == graph.note_count()) {
      visit(path, cost);
      return;
    }
    for (int c = 0; c < graph.candidate_count(k); ++c) {
      const double step = k == 0 ? 0.0 : graph.TransitionCost(k - 1, path[k - 1], c);
      if (std::isinf(step)) continue;
      path[k] = c;
      extend(k + 1, cost + step + graph.candidate(k, c).unary);
    }
  };
  extend(0, 0.0);
}

std::tuple<int, int, int> Label(const Candidate& c) { return {c.string, c.finger, c.position}; }

TEST(Fingering, PositionNumbersFollowTheMajorScaleOfTheString) {
  // Conventional positions: the first finger on the string's 2nd, 3rd, 4th ... degree
  // (A string: B, C#, D, E, F#, G#, A); half position and lowered frames count as the
  // position above (Bb: 1, C: 2, Eb: 4).
  const std::map<int, int> expected = {{1, 1},  {2, 1},   {3, 2},   {4, 2},  {5, 3},  {6, 4},
                                       {7, 4},  {8, 5},   {9, 5},   {11, 6}, {12, 7}, {14, 8},
                                       {16, 9}, {17, 10}, {19, 11}, {21, 12}};
  for (const auto& [frame, position] : expected)
    EXPECT_EQ(PositionNumber(frame), position) << frame;
  EXPECT_THROW(PositionNumber(0), std::out_of_range);
}

TEST(Fingering, HandSpanScalesWithTheHand) {
  const HandSpan adult = FingeringHandSpan(HandModel::Adult());
  const HandSpan small = FingeringHandSpan(HandModel::Adult(0.8));
  EXPECT_DOUBLE_EQ(adult.natural_m[0], 0.0);
  for (int f = 0; f < kFingerCount; ++f) {
    if (f > 0) EXPECT_GT(adult.natural_m[f], adult.natural_m[f - 1]);
    EXPECT_GT(adult.max_forward_m[f], adult.comfortable_forward_m[f]);
    EXPECT_NEAR(small.natural_m[f], 0.8 * adult.natural_m[f], 1e-12);
    EXPECT_NEAR(small.comfortable_back_m[f], 0.8 * adult.comfortable_back_m[f], 1e-12);
    EXPECT_NEAR(small.max_forward_m[f], 0.8 * adult.max_forward_m[f], 1e-12);
  }
  // The pads' natural places span about the knuckles' width (index to little knuckle
  // 50 mm apart in the adult model) plus the fingers' fan: a first-position fourth.
  EXPECT_GT(adult.natural_m[3], 0.050);
  EXPECT_LT(adult.natural_m[3], StopDistance(ViolinModel(), 7) - StopDistance(ViolinModel(), 1));
  EXPECT_NEAR(adult.pad_width_m, 2.0 * HandModel::Adult().digits[kIndex].pad_radius_m, 1e-12);
}

TEST(Fingering, EveryCandidateSoundsItsPitchWithinTheHandsReach) {
  const FingeringModel model = AdultModel();
  std::mt19937 rng(1);
  const std::vector<FingeringNote> notes = RandomNotes(rng, 300);
  const FingeringGraph graph(model, notes);
  for (int k = 0; k < graph.note_count(); ++k) {
    const FingeringNote& note = notes[graph.order()[k]];
    ASSERT_GT(graph.candidate_count(k), 0);
    for (int c = 0; c < graph.candidate_count(k); ++c) {
      const Candidate& cand = graph.candidate(k, c);
      EXPECT_EQ(OpenPitch(cand.string) + cand.semitones, note.pitch_midi);
      EXPECT_EQ(cand.finger == kOpenString, cand.semitones == 0);
      EXPECT_EQ(cand.position, PositionNumber(cand.frame));
      EXPECT_DOUBLE_EQ(cand.frame_x_m, StopDistance(model.violin, cand.frame));
      EXPECT_GE(cand.unary, 0.0);
      if (cand.finger == kOpenString) continue;
      // The pad lies within the finger's reach of its natural place in the frame.
      const double scale =
          (StopDistance(model.violin, cand.frame + 1) - StopDistance(model.violin, cand.frame)) /
          (StopDistance(model.violin, 3) - StopDistance(model.violin, 2));
      const double offset = StopDistance(model.violin, cand.semitones) - cand.frame_x_m -
                            scale * model.span.natural_m[cand.finger - 1];
      const double opening = cand.finger == 1 ? -offset : offset;
      EXPECT_LE(opening, model.span.OpeningMax(cand.finger) + 1e-12);
      EXPECT_LE(-opening, model.span.ClosingMax(cand.finger, scale) + 1e-12);
    }
  }
}

TEST(Fingering, StepCostsAgreeWithTransitionCosts) {
  std::mt19937 rng(2);
  const FingeringGraph graph(AdultModel(), RandomNotes(rng, 200));
  std::vector<double> step;
  for (int k = 0; k + 1 < graph.note_count(); ++k) {
    step.resize(graph.candidate_count(k + 1));
    for (int a = 0; a < graph.candidate_count(k); ++a) {
      graph.StepCosts(k, a, step.data());
      for (int b = 0; b < graph.candidate_count(k + 1); ++b) {
        const double expected = graph.TransitionCost(k, a, b) + graph.candidate(k + 1, b).unary;
        if (std::isinf(expected)) {
          EXPECT_TRUE(std::isinf(step[b]));
        } else {
          EXPECT_NEAR(step[b], expected, 1e-12);
        }
      }
    }
  }
}

// The search's pruning rests on three facts about a step, checked here against
// TransitionCost (on random notes, chords among them, and on broken thirds): a note's runs
// cover its candidates in order, each run's on one string with one finger and frames within
// the run's range; a run's part of a step costs what the whole step does there; and no step
// onto a run costs less than its target's unary effort plus the step's lower bound for the
// run (infinite only where every candidate is impossible).
void ExpectStepRunsAndBoundsAgree(const FingeringGraph& graph) {
  std::vector<double> part;
  int64_t bounded = 0, beyond_crossing = 0;
  for (int k = 0; k + 1 < graph.note_count(); ++k) {
    int covered = 0;
    for (int r = graph.first_run(k + 1, 0); r < graph.first_run(k + 1, kStringCount); ++r) {
      const FingeringGraph::Run& run = graph.run(r);
      ASSERT_EQ(run.begin, covered) << "note " << k + 1 << " run " << r;
      ASSERT_LT(run.begin, run.end);
      covered = run.end;
      for (int b = run.begin; b < run.end; ++b) {
        const Candidate& to = graph.candidate(k + 1, b);
        ASSERT_EQ(to.string, run.string);
        ASSERT_EQ(to.finger, run.finger);
        ASSERT_EQ(to.semitones, run.semitones);
        ASSERT_GE(to.frame, run.frame_low);
        ASSERT_LE(to.frame, run.frame_high);
      }
    }
    ASSERT_EQ(covered, graph.candidate_count(k + 1));
    for (int a = 0; a < graph.candidate_count(k); ++a) {
      const FingeringGraph::Step step(graph, k, a);
      for (int r = graph.first_run(k + 1, 0); r < graph.first_run(k + 1, kStringCount); ++r) {
        const FingeringGraph::Run& run = graph.run(r);
        part.resize(run.end - run.begin);
        step.RunCosts(run, part.data());
        const double bound = step.LowerBound(run);
        bool any_possible = false;
        for (int b = run.begin; b < run.end; ++b) {
          const double transition = graph.TransitionCost(k, a, b);
          if (std::isinf(transition)) {
            EXPECT_TRUE(std::isinf(part[b - run.begin]));
            continue;
          }
          any_possible = true;
          EXPECT_NEAR(part[b - run.begin], transition + graph.candidate(k + 1, b).unary, 1e-12);
          EXPECT_LE(bound, transition + 1e-12);
          bounded += bound > 0.0;
        }
        if (!any_possible) continue;
        EXPECT_FALSE(std::isinf(bound));
        // On the same string no crossing is paid: a positive bound there is the shift's or
        // the same finger's.
        beyond_crossing += run.string == graph.candidate(k, a).string && bound > 0.0;
      }
    }
  }
  EXPECT_GT(bounded, 0);  // the bound is not trivially zero on these notes
  EXPECT_GT(beyond_crossing, 0);
}

// G major in broken thirds from G3-B3 up to B5-D6, in eighths at quarter = 120: each pair a
// broken double stop, the pairs one run of them (the steps that are neither melody nor chord).
std::vector<FingeringNote> BrokenThirds() {
  const int steps[] = {2, 2, 1, 2, 2, 2, 1};
  std::vector<int> scale = {55};
  for (int i = 0; scale.back() < 86; ++i) scale.push_back(scale.back() + steps[i % 7]);
  std::vector<FingeringNote> notes;
  for (size_t i = 0; i + 2 < scale.size(); ++i) {
    for (const int pitch : {scale[i], scale[i + 2]}) {
      notes.push_back({pitch, 0.25 * static_cast<double>(notes.size()), 0.25, 0.5});
    }
  }
  return notes;
}

TEST(Fingering, StepRunsAndLowerBoundsAgreeWithTransitionCosts) {
  std::mt19937 rng(3);
  ExpectStepRunsAndBoundsAgree(FingeringGraph(AdultModel(), RandomNotes(rng, 200)));
  ExpectStepRunsAndBoundsAgree(FingeringGraph(AdultModel(), BrokenThirds()));
}

TEST(Fingering, BestFirstSearchFindsTheDynamicProgrammesOptimum) {
  const FingeringModel model = AdultModel();
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> length(1, 80);
  for (int trial = 0; trial < 150; ++trial) {
    std::vector<FingeringNote> notes = RandomNotes(rng, length(rng));
    // Now and then a printed string or finger.
    for (FingeringNote& note : notes) {
      if (rng() % 13 == 0) note.finger = static_cast<int>(rng() % 5);
      if (rng() % 17 == 0) note.string = static_cast<int>(rng() % 4);
    }
    const FingeringGraph graph(model, notes);
    FingeringSummary search, dp;
    const Fingering a = SolveBestFirst(graph, &search);
    const Fingering b = SolveDynamicProgramming(graph, &dp);
    ASSERT_EQ(search.status, dp.status) << "trial " << trial;
    if (dp.status != FingeringStatus::kOptimal) continue;
    EXPECT_NEAR(a.total_cost, b.total_cost, 1e-9 * (1.0 + b.total_cost)) << "trial " << trial;
    EXPECT_LE(search.initial_cost, a.total_cost + 1e-9);
    EXPECT_LE(search.nodes_expanded, search.candidates);
    for (size_t i = 0; i < notes.size(); ++i) {
      if (notes[i].string >= 0) EXPECT_EQ(a.string[i], notes[i].string);
      if (notes[i].finger >= 0) EXPECT_EQ(a.finger[i], notes[i].finger);
      EXPECT_TRUE(SoundsPitch(model, notes[i].pitch_midi, a.string[i], a.finger[i], a.frame[i]));
      EXPECT_EQ(a.position[i], PositionNumber(a.frame[i]));
    }
    EXPECT_TRUE(ChordsArePlayable(notes, a)) << "trial " << trial;
  }
}

TEST(Fingering, ShortSequencesAgreeWithEnumeration) {
  const FingeringModel model = AdultModel();
  std::mt19937 rng(4);
  for (int trial = 0; trial < 12; ++trial) {
    const FingeringGraph graph(model, RandomNotes(rng, 3));
    double best = kInfiniteEffort;
    // Per serial note and label: the cheapest complete path through it.
    std::vector<std::map<std::tuple<int, int, int>, double>> through(graph.note_count());
    // Per label sequence: its cheapest path.
    std::map<std::vector<std::tuple<int, int, int>>, double> by_labels;
    EnumeratePaths(graph, [&](const std::vector<int>& path, double cost) {
      best = std::min(best, cost);
      std::vector<std::tuple<int, int, int>> labels;
      for (int k = 0; k < graph.note_count(); ++k) {
        const auto label = Label(graph.candidate(k, path[k]));
        labels.push_back(label);
        auto [it, fresh] = through[k].try_emplace(label, cost);
        if (!fresh) it->second = std::min(it->second, cost);
      }
      auto [it, fresh] = by_labels.try_emplace(labels, cost);
      if (!fresh) it->second = std::min(it->second, cost);
    });
    FingeringSummary summary;
    const Fingering search = SolveBestFirst(graph, &summary);
    if (std::isinf(best)) {
      EXPECT_EQ(summary.status, FingeringStatus::kInfeasible);
      continue;
    }
    EXPECT_NEAR(search.total_cost, best, 1e-9);
    // Min-marginals: every placement of every note with its best total.
    const auto alternatives = PlacementAlternatives(graph);
    for (int k = 0; k < graph.note_count(); ++k) {
      const auto& list = alternatives[graph.order()[k]];
      ASSERT_EQ(list.size(), through[k].size());
      for (size_t j = 0; j < list.size(); ++j) {
        const auto label = std::make_tuple(list[j].placement.string, list[j].placement.finger,
                                           list[j].placement.position);
        EXPECT_NEAR(list[j].total_cost, through[k].at(label), 1e-9);
        if (j > 0) EXPECT_GE(list[j].total_cost, list[j - 1].total_cost);
      }
      EXPECT_NEAR(list.front().total_cost, best, 1e-9);
    }
    // The k best distinct fingerings are the cheapest label sequences.
    std::vector<double> expected;
    for (const auto& [labels, cost] : by_labels) expected.push_back(cost);
    std::sort(expected.begin(), expected.end());
    const int k = std::min<int>(6, static_cast<int>(expected.size()));
    const std::vector<Fingering> kbest = KBestFingerings(graph, 6);
    ASSERT_EQ(static_cast<int>(kbest.size()), k);
    for (int j = 0; j < k; ++j) EXPECT_NEAR(kbest[j].total_cost, expected[j], 1e-9) << j;
  }
}

TEST(Fingering, KBestFingeringsAreDistinctAndCheapestFirst) {
  std::mt19937 rng(5);
  const FingeringGraph graph(AdultModel(), RandomNotes(rng, 60));
  const std::vector<Fingering> best = KBestFingerings(graph, 8);
  ASSERT_EQ(best.size(), 8u);
  EXPECT_NEAR(best[0].total_cost, SolveDynamicProgramming(graph).total_cost, 1e-9);
  std::set<std::vector<int>> seen;
  for (size_t j = 0; j < best.size(); ++j) {
    if (j > 0) EXPECT_GE(best[j].total_cost, best[j - 1].total_cost - 1e-12);
    std::vector<int> labels;
    for (size_t i = 0; i < best[j].string.size(); ++i) {
      labels.insert(labels.end(), {best[j].string[i], best[j].finger[i], best[j].position[i]});
    }
    EXPECT_TRUE(seen.insert(labels).second) << "fingering " << j << " repeats an earlier one";
  }
}

TEST(Fingering, ForbiddingAPlacementFindsTheBestOtherOne) {
  const FingeringModel model = AdultModel();
  std::mt19937 rng(6);
  const std::vector<FingeringNote> notes = RandomNotes(rng, 40);
  const FingeringGraph graph(model, notes);
  const Fingering best = SolveBestFirst(graph);
  const auto alternatives = PlacementAlternatives(graph);
  for (int i : {0, 7, 19, 39}) {
    const Placement chosen{best.string[i], best.finger[i], best.position[i]};
    const FingeringGraph again(model, notes, {{i, chosen}});
    FingeringSummary again_summary;
    const Fingering other = SolveBestFirst(again, &again_summary);
    // A note only one placement plays (in a chord that fixes it) has nothing else.
    ASSERT_GE(alternatives[i].size(), 1u);
    if (alternatives[i].size() == 1) {
      EXPECT_EQ(again_summary.status, FingeringStatus::kInfeasible) << i;
      continue;
    }
    ASSERT_EQ(again_summary.status, FingeringStatus::kOptimal) << i;
    EXPECT_FALSE(other.string[i] == chosen.string && other.finger[i] == chosen.finger &&
                 other.position[i] == chosen.position);
    // The new optimum is the note's second alternative (exact min-marginals).
    EXPECT_NEAR(other.total_cost, alternatives[i][1].total_cost, 1e-9);
  }
  // Forbidding every finger on every string leaves nothing: a status, not an exception.
  const FingeringGraph none(model, notes, {{5, Placement{}}});
  FingeringSummary summary;
  EXPECT_TRUE(SolveBestFirst(none, &summary).string.empty());
  EXPECT_EQ(summary.status, FingeringStatus::kInfeasible);
  EXPECT_FALSE(none.feasible());
  EXPECT_TRUE(KBestFingerings(none, 3).empty());
}

TEST(Fingering, PrintedStringsAndFingersAreKept) {
  const FingeringModel model = AdultModel();
  // A4 printed on the G string (sul G), then E5 with the fourth finger.
  std::vector<FingeringNote> notes = {{69, 0.0, 0.5}, {71, 0.5, 0.5}, {76, 1.0, 0.5}};
  notes[0].string = kStringG;
  notes[2].finger = 4;
  const Fingering f = SolveBestFirst(FingeringGraph(model, notes));
  EXPECT_EQ(f.string[0], kStringG);
  EXPECT_EQ(f.finger[2], 4);
  EXPECT_NE(f.string[2], kStringE);  // E5 with a finger: not the open E string
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(SoundsPitch(model, notes[i].pitch_midi, f.string[i], f.finger[i], f.frame[i]));
  }
}

TEST(Fingering, ChordsUseRisingNeighbouringStringsAndOneFrame) {
  const FingeringModel model = AdultModel();
  // G major chord G3 D4 B4 G5 (four strings), then a double-stop fifth D5-A5 (one finger
  // across two strings), then a sixth given highest note first.
  const std::vector<FingeringNote> notes = {{55, 0.0, 1.0, 0.8, 0}, {62, 0.0, 1.0, 0.8, 0},
                                            {71, 0.0, 1.0, 0.8, 0}, {79, 0.0, 1.0, 0.8, 0},
                                            {74, 1.0, 1.0, 0.5, 1}, {81, 1.0, 1.0, 0.5, 1},
                                            {72, 2.0, 1.0, 0.5, 2}, {64, 2.0, 1.0, 0.5, 2}};
  const FingeringGraph graph(model, notes);
  EXPECT_EQ(graph.order(), (std::vector<int>{0, 1, 2, 3, 4, 5, 7, 6}));
  const Fingering f = SolveBestFirst(graph);
  ASSERT_EQ(f.string.size(), notes.size());
  for (int s = 0; s < 4; ++s) EXPECT_EQ(f.string[s], s);
  for (const auto& [low, high] : {std::pair{4, 5}, std::pair{7, 6}}) {
    EXPECT_EQ(f.string[high], f.string[low] + 1);
    if (f.finger[low] > 0 && f.finger[high] > 0) EXPECT_EQ(f.frame[low], f.frame[high]);
  }
  // The fifth D5-A5 stops both strings at the same place: one finger may hold both.
  EXPECT_TRUE(f.finger[4] != f.finger[5] || notes[5].pitch_midi - notes[4].pitch_midi == 7);
  for (size_t i = 0; i < notes.size(); ++i) {
    EXPECT_TRUE(SoundsPitch(model, notes[i].pitch_midi, f.string[i], f.finger[i], f.frame[i]));
  }
  // Two notes that need the same string cannot sound together.
  const std::vector<FingeringNote> clash = {{55, 0.0, 1.0, 0.5, 0}, {57, 0.0, 1.0, 0.5, 0}};
  FingeringSummary summary;
  SolveBestFirst(FingeringGraph(model, clash), &summary);
  EXPECT_EQ(summary.status, FingeringStatus::kInfeasible);
}

// Every way to finger a chord of three or four notes alone, printed note by note: the graph
// finds a fingering exactly when a hand can hold it (the violinist's rule of
// ChordsArePlayable, and a frame from which every stopped note's finger reaches its stop),
// and the free search's optimum is the cheapest of them.
TEST(Fingering, ChordsOfThreeAndFourNotesAreFingeredExactlyAsAHandHoldsThem) {
  const FingeringModel model = AdultModel();
  // Each chord and whether this hand can hold it at all.
  const std::vector<std::pair<std::vector<int>, bool>> chords = {
      {{60, 69, 75}, true},       // C4 A4 D#5 (Clara Schumann, op. 17/iii, measure 57)
      {{55, 62, 71, 79}, true},   // G3 D4 B4 G5: open, open, stopped, stopped
      {{57, 64, 71, 78}, false},  // A3 E4 B4 F#5: one stop on all four strings, no finger
                                  // across three, two fingers never at one place
      {{59, 62, 72}, true},       // B3 D4 C5: stopped, open, stopped
      {{60, 67, 74}, true},       // C4 G4 D5: one stop on three strings
      {{58, 65, 74, 81}, true},   // Bb3 F4 D5 A5: two fifths
      {{56, 65, 71}, true},       // G#3 F4 B4
      {{64, 71, 78, 84}, true},   // E4 B4 F#5 C6: high on the lower strings
  };
  for (const auto& [pitches, can_hold] : chords) {
    const int size = static_cast<int>(pitches.size());
    std::vector<FingeringNote> notes;
    for (int p : pitches) notes.push_back({p, 0.0, 1.0, 0.5, 0});
    double cheapest = kInfiniteEffort;
    int playable = 0;
    for (int lowest = 0; lowest + size <= kStringCount; ++lowest) {
      std::vector<int> semitones;
      for (int i = 0; i < size; ++i) semitones.push_back(pitches[i] - OpenPitch(lowest + i));
      if (*std::min_element(semitones.begin(), semitones.end()) < 0) continue;
      int assignments = 1;
      for (int i = 0; i < size; ++i) assignments *= kLastFinger + 1;
      for (int code = 0; code < assignments; ++code) {
        Fingering printed;
        for (int i = 0, rest = code; i < size; ++i, rest /= kLastFinger + 1) {
          notes[i].string = lowest + i;
          notes[i].finger = rest % (kLastFinger + 1);
          printed.string.push_back(notes[i].string);
          printed.finger.push_back(notes[i].finger);
          printed.frame.push_back(0);  // one frame for all: ChordsArePlayable checks the rest
        }
        bool holds = ChordsArePlayable(notes, printed);
        bool reached = false;
        for (int frame = 1; frame <= HighestSemitone(model.violin) && holds && !reached; ++frame) {
          reached = true;
          for (int i = 0; i < size; ++i) {
            reached =
                reached && SoundsPitch(model, pitches[i], notes[i].string, notes[i].finger, frame);
          }
        }
        holds = holds && reached;
        FingeringSummary summary;
        const Fingering f = SolveDynamicProgramming(FingeringGraph(model, notes), &summary);
        ASSERT_EQ(summary.status == FingeringStatus::kOptimal, holds)
            << "chord " << pitches[0] << " .. on string " << lowest << ", fingers " << code;
        if (!holds) continue;
        ++playable;
        cheapest = std::min(cheapest, f.total_cost);
        EXPECT_TRUE(ChordsArePlayable(notes, f));
        for (int i = 0; i < size; ++i)
          EXPECT_TRUE(SoundsPitch(model, pitches[i], f.string[i], f.finger[i], f.frame[i]));
      }
    }
    for (FingeringNote& note : notes) note.string = note.finger = -1;
    FingeringSummary search;
    const Fingering best = SolveBestFirst(FingeringGraph(model, notes), &search);
    EXPECT_EQ(playable > 0, can_hold) << pitches[0];
    if (playable == 0) {
      EXPECT_EQ(search.status, FingeringStatus::kInfeasible) << pitches[0];
      continue;
    }
    ASSERT_EQ(search.status, FingeringStatus::kOptimal) << pitches[0];
    EXPECT_NEAR(best.total_cost, cheapest, 1e-9) << pitches[0];
    EXPECT_TRUE(ChordsArePlayable(notes, best));
  }
}

TEST(Fingering, ASmallerHandFingersAPassageDifferently) {
  // A first-position passage on the A string spanning a fourth between first and fourth
  // finger (B C# D E and back) at a moderate tempo.
  std::vector<FingeringNote> notes;
  const int pitches[] = {71, 73, 74, 76, 74, 73, 71, 73, 74, 76};
  for (int i = 0; i < 10; ++i) notes.push_back({pitches[i], 0.4 * i, 0.4});
  const Fingering adult = SolveBestFirst(FingeringGraph(AdultModel(), notes));
  const Fingering small = SolveBestFirst(
      FingeringGraph(FingeringModel::From(HandModel::Adult(0.8), ViolinModel()), notes));
  EXPECT_NE(adult.finger, small.finger);
}

TEST(Fingering, BadInputIsRejectedWithTheNoteNamed) {
  const FingeringModel model = AdultModel();
  EXPECT_THROW(FingeringGraph(model, {{54, 0.0, 0.5}}), std::invalid_argument);  // below G3
  EXPECT_THROW(FingeringGraph(model, {{60, 1.0, 0.5}, {62, 0.5, 0.5}}), std::invalid_argument);
  EXPECT_THROW(FingeringGraph(model, {{60, 0.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(FingeringGraph(model, {{60, 0.0, NAN}}), std::invalid_argument);
  EXPECT_THROW(FingeringGraph(model, {{60, 0.0, 0.5, 1.5}}), std::invalid_argument);
  EXPECT_THROW(FingeringGraph(model, {{60, 0.0, 0.5, 0.5, -1, 4}}), std::invalid_argument);
  std::vector<FingeringNote> five;
  for (int p : {55, 62, 69, 76, 79}) five.push_back({p, 0.0, 0.5, 0.5, 0});
  EXPECT_THROW(FingeringGraph(model, five), std::invalid_argument);
  EXPECT_THROW(FingeringGraph(model, {{60, 0.0, 0.5}}, {{3, Placement{}}}), std::out_of_range);
  try {
    FingeringGraph(model, {{60, 0.0, 0.5}, {30, 0.5, 0.5}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("note 1 (pitch 30)"), std::string::npos) << e.what();
  }
  FingeringOptions options;
  options.shift_weight = -1.0;
  EXPECT_THROW(FingeringModel::From(HandModel::Adult(), ViolinModel(), options),
               std::invalid_argument);
}

}  // namespace
}  // namespace violinhand

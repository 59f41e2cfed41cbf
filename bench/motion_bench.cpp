// The synthesis of the optimisation mode, frame by frame: the whole driver (timeline targets,
// wrist and finger solve, thumb, bow) over a scale that shifts, and its cheap parts alone.
#include <benchmark/benchmark.h>

#include "violinhand/motion.hpp"

namespace violinhand {
namespace {

// Two octaves of G major up and down in eighths at quarter = 72 from the open G: first
// position on G, D and A (fingers 0 1 2 3 per string), then up to third position on the E
// string. (string, semitones, finger, position).
std::vector<FingeredNote> ScaleInEighths() {
  const int up[][4] = {{0, 0, 0, 1}, {0, 2, 1, 1}, {0, 4, 2, 1}, {0, 5, 3, 1},
                       {1, 0, 0, 1}, {1, 2, 1, 1}, {1, 4, 2, 1}, {1, 5, 3, 1},
                       {2, 0, 0, 1}, {2, 2, 1, 1}, {2, 3, 2, 1}, {2, 5, 3, 1},
                       {3, 2, 1, 3}, {3, 3, 1, 3}, {3, 5, 2, 3}, {3, 7, 3, 3}};
  const double eighth_s = 60.0 / 72.0 / 2.0;
  const ViolinModel violin;
  std::vector<FingeredNote> notes;
  const int count = sizeof(up) / sizeof(up[0]);
  for (int i = 0; i < 2 * count - 1; ++i) {
    const int* row = up[i < count ? i : 2 * count - 2 - i];
    FingeredNote n;
    n.onset_s = i * eighth_s;
    n.duration_s = eighth_s;
    n.string = row[0];
    n.pitch_midi = violin.open_pitch_midi[row[0]] + row[1];
    n.finger = row[2];
    n.position = row[3];
    notes.push_back(n);
  }
  return notes;
}

void BM_SynthesisPerFrame(benchmark::State& state) {
  const HandModel hand = HandModel::Adult();
  const ViolinModel violin;
  const std::vector<FingeredNote> notes = ScaleInEighths();
  SynthesisOptions options;
  double frames = 0.0, evaluations = 0.0, music_s = 0.0;
  for (auto _ : state) {
    const Performance p = Synthesize(hand, violin, notes, options);
    frames += p.time_s.size();
    music_s += p.time_s.back();
    for (int e : p.evaluations) evaluations += e;
  }
  state.counters["frames"] = benchmark::Counter(frames, benchmark::Counter::kAvgIterations);
  state.counters["s_per_frame"] =
      benchmark::Counter(frames, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["music_s_per_s"] = benchmark::Counter(music_s, benchmark::Counter::kIsRate);
  state.counters["evaluations_per_frame"] = evaluations / frames;
}
BENCHMARK(BM_SynthesisPerFrame)->Unit(benchmark::kMillisecond);

void BM_TimelineTargetsAt(benchmark::State& state) {
  const Timeline timeline =
      BuildTimeline(ViolinModel(), HandModel::Adult(), ScaleInEighths(), TimelineOptions());
  const int frames = timeline.FrameCount(60.0);
  int n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(timeline.TargetsAt(n / 60.0));
    n = (n + 1) % frames;
  }
}
BENCHMARK(BM_TimelineTargetsAt);

void BM_BowAt(benchmark::State& state) {
  const ViolinModel violin;
  const Bowing bowing = PlanBowing(violin, ScaleInEighths(), BowOptions());
  const double end_s = bowing.strokes.back().end_s;
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bowing.At(violin, t));
    t = t + 1.0 / 60.0 > end_s ? 0.0 : t + 1.0 / 60.0;
  }
}
BENCHMARK(BM_BowAt);

}  // namespace
}  // namespace violinhand

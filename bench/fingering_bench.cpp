// The fingering search on melodies of 500, 2,000 and 8,000 notes (issue 9: a 2,000-note part
// in <= 50 ms, linear in the notes), beside the exact dynamic programme on the same graph.
// The melodies are seeded random walks shaped like a violin part: mostly steps and small
// leaps between G3 and E6, some double stops, eighth to half notes at quarter = 100.
#include <benchmark/benchmark.h>

#include <iterator>
#include <memory>
#include <random>
#include <vector>

#include "violinhand/fingering.hpp"

namespace violinhand {
namespace {

std::vector<FingeringNote> ViolinLikeMelody(int count, unsigned seed) {
  std::mt19937 rng(seed);
  const int intervals[] = {-2, -1, 1, 2, -2, -1, 1, 2, -3, 3, -4, 4, 5, -5, 0, 7, -7, 12, -12};
  const double beats[] = {0.5, 0.5, 0.5, 0.25, 0.25, 1.0, 1.0, 1.5, 2.0};
  std::uniform_int_distribution<int> pick_interval(0, std::size(intervals) - 1);
  std::uniform_int_distribution<int> pick_beats(0, std::size(beats) - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double second_per_beat = 0.6;
  std::vector<FingeringNote> notes;
  int pitch = 67, chord = 0;
  double onset = 0.0;
  while (static_cast<int>(notes.size()) < count) {
    int next = pitch + intervals[pick_interval(rng)];
    if (next < 55 || next > 88) next = pitch - (next > pitch ? 2 : -2);
    pitch = next;
    const double duration = beats[pick_beats(rng)] * second_per_beat;
    const double velocity = 0.3 + 0.5 * unit(rng);
    if (unit(rng) < 0.03 && pitch >= 64 && static_cast<int>(notes.size()) + 2 <= count) {
      // A sixth below on the neighbouring string: a double stop.
      notes.push_back({pitch - 9, onset, duration, velocity, chord});
      notes.push_back({pitch, onset, duration, velocity, chord});
      ++chord;
    } else {
      notes.push_back({pitch, onset, duration, velocity});
    }
    onset += duration;
  }
  return notes;
}

class FingeringFixture : public benchmark::Fixture {
 public:
  void SetUp(const benchmark::State& state) override {
    const FingeringModel model = FingeringModel::From(HandModel::Adult(), ViolinModel());
    graph_ = std::make_unique<FingeringGraph>(model, ViolinLikeMelody(state.range(0), 9));
  }
  void TearDown(const benchmark::State&) override { graph_.reset(); }

 protected:
  std::unique_ptr<FingeringGraph> graph_;
};

BENCHMARK_DEFINE_F(FingeringFixture, BestFirstSearch)(benchmark::State& state) {
  FingeringSummary summary;
  for (auto _ : state) benchmark::DoNotOptimize(SolveBestFirst(*graph_, &summary));
  state.counters["notes"] = graph_->note_count();
  state.counters["candidates"] = static_cast<double>(summary.candidates);
  state.counters["expanded"] = static_cast<double>(summary.nodes_expanded);
  state.counters["peak_bytes"] = static_cast<double>(summary.peak_memory_bytes);
  state.counters["bytes_per_note"] =
      static_cast<double>(summary.peak_memory_bytes) / graph_->note_count();
  state.SetComplexityN(state.range(0));
}

BENCHMARK_DEFINE_F(FingeringFixture, DynamicProgramming)(benchmark::State& state) {
  FingeringSummary summary;
  for (auto _ : state) benchmark::DoNotOptimize(SolveDynamicProgramming(*graph_, &summary));
  state.counters["peak_bytes"] = static_cast<double>(summary.peak_memory_bytes);
  state.SetComplexityN(state.range(0));
}

// Building the graph (candidates and their efforts) is part of fingering a part.
static void BM_FingeringGraph(benchmark::State& state) {
  const FingeringModel model = FingeringModel::From(HandModel::Adult(), ViolinModel());
  const std::vector<FingeringNote> notes = ViolinLikeMelody(state.range(0), 9);
  for (auto _ : state) benchmark::DoNotOptimize(FingeringGraph(model, notes));
  state.SetComplexityN(state.range(0));
}

BENCHMARK_REGISTER_F(FingeringFixture, BestFirstSearch)
    ->Arg(500)
    ->Arg(2000)
    ->Arg(8000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK_REGISTER_F(FingeringFixture, DynamicProgramming)
    ->Arg(500)
    ->Arg(2000)
    ->Arg(8000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK(BM_FingeringGraph)
    ->Arg(500)
    ->Arg(2000)
    ->Arg(8000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace
}  // namespace violinhand

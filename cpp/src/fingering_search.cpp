// Solvers over a FingeringGraph: best-first search, the exact dynamic programme, forward and
// backward costs (min-marginals) and the k best fingerings.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <queue>
#include <stdexcept>
#include <string>
#include <vector>

#include "violinhand/fingering.hpp"

namespace violinhand {
namespace {

// Flat index of every candidate: node(k, c) = offset[k] + c.
std::vector<int> Offsets(const FingeringGraph& graph) {
  std::vector<int> offsets(graph.note_count() + 1, 0);
  for (int k = 0; k < graph.note_count(); ++k)
    offsets[k + 1] = offsets[k] + graph.candidate_count(k);
  return offsets;
}

int LabelOf(const Candidate& c) {
  return (c.string * (kLastFinger + 1) + c.finger) * 1024 + c.position;
}

// One pass of the dynamic programme over every node (flat index): its cost and the node of
// the neighbouring note it is linked to.
struct Pass {
  explicit Pass(int nodes) : cost(nodes, kInfiniteEffort), link(nodes, -1) {}
  std::vector<double> cost;
  std::vector<int> link;
};

// Forward: cost = the cheapest prefix ending in candidate c of note k, its own unary
// included; link = the candidate of note k - 1 it came from.
Pass ForwardPass(const FingeringGraph& graph, const std::vector<int>& offsets) {
  Pass fw(offsets.back());
  const int n = graph.note_count();
  if (n == 0) return fw;
  for (int c = 0; c < graph.candidate_count(0); ++c) fw.cost[c] = graph.candidate(0, c).unary;
  std::vector<double> step;
  for (int k = 0; k + 1 < n; ++k) {
    step.resize(graph.candidate_count(k + 1));
    double* next = &fw.cost[offsets[k + 1]];
    int* back = &fw.link[offsets[k + 1]];
    for (int a = 0; a < graph.candidate_count(k); ++a) {
      const double g = fw.cost[offsets[k] + a];
      if (g == kInfiniteEffort) continue;
      graph.StepCosts(k, a, step.data());
      for (size_t b = 0; b < step.size(); ++b) {
        if (g + step[b] < next[b]) {
          next[b] = g + step[b];
          back[b] = a;
        }
      }
    }
  }
  return fw;
}

// Backward: cost = the cheapest way to finish after candidate c of note k (notes k + 1 ..
// n - 1, c's unary excluded); link = the candidate of note k + 1 it goes on to.
Pass BackwardPass(const FingeringGraph& graph, const std::vector<int>& offsets) {
  Pass bw(offsets.back());
  const int n = graph.note_count();
  if (n == 0) return bw;
  for (int c = 0; c < graph.candidate_count(n - 1); ++c) bw.cost[offsets[n - 1] + c] = 0.0;
  std::vector<double> step;
  for (int k = n - 2; k >= 0; --k) {
    step.resize(graph.candidate_count(k + 1));
    const double* rest = &bw.cost[offsets[k + 1]];
    for (int a = 0; a < graph.candidate_count(k); ++a) {
      graph.StepCosts(k, a, step.data());
      double best = kInfiniteEffort;
      int best_b = -1;
      for (size_t b = 0; b < step.size(); ++b) {
        if (step[b] + rest[b] < best) {
          best = step[b] + rest[b];
          best_b = static_cast<int>(b);
        }
      }
      bw.cost[offsets[k] + a] = best;
      bw.link[offsets[k] + a] = best_b;
    }
  }
  return bw;
}

// The search's estimate of the rest after a candidate: the cheapest way to finish counting
// only the shift term (at its lower bound, ShiftLowerBound) and the notes' own efforts,
// computed backwards over the frames of each note. Every other transition term is >= 0, so
// h(a) <= TransitionCost(a, b) + unary(b) + h(b) for every step a -> b: the estimate is
// admissible and consistent, and the first complete fingering taken off the queue is optimal.
class FrameHeuristic {
 public:
  FrameHeuristic(const FingeringGraph& graph, const std::vector<int>& offsets)
      : h_(offsets.back(), kInfiniteEffort) {
    const int n = graph.note_count();
    Layer here, next;
    std::vector<double> rest_by_frame(kMaxFrame + 1);
    for (int k = n - 1; k >= 0; --k) {
      here.Build(graph, k);
      for (size_t a = 0; a < here.frames.size(); ++a) {
        if (k == n - 1) {
          here.rest[a] = 0.0;
          continue;
        }
        double best = kInfiniteEffort;
        for (size_t b = 0; b < next.frames.size(); ++b) {
          double step = next.stopped[b] + graph.ShiftLowerBound(k, here.frames[a], next.frames[b]);
          if (here.frames[a] == next.frames[b]) step = std::min(step, next.open[b]);
          best = std::min(best, step + next.rest[b]);
        }
        here.rest[a] = best;
      }
      for (size_t a = 0; a < here.frames.size(); ++a) rest_by_frame[here.frames[a]] = here.rest[a];
      for (int c = 0; c < graph.candidate_count(k); ++c) {
        h_[offsets[k] + c] = rest_by_frame[graph.candidate(k, c).frame];
      }
      std::swap(here, next);
    }
  }

  /// Estimate for candidate `node` (flat index).
  double operator()(int node) const { return h_[node]; }

 private:
  static constexpr int kMaxFrame = 64;  // more semitones than any fingerboard has

  // The distinct frames of one note, the cheapest own effort of a stopped and of an open
  // candidate in each (an open string keeps the frame), and the estimate after each.
  struct Layer {
    std::vector<int> frames;
    std::vector<double> stopped, open, rest;

    void Build(const FingeringGraph& graph, int k) {
      int slot[kMaxFrame + 1];
      std::fill(std::begin(slot), std::end(slot), -1);
      frames.clear();
      stopped.clear();
      open.clear();
      for (int c = 0; c < graph.candidate_count(k); ++c) {
        const Candidate& cand = graph.candidate(k, c);
        if (slot[cand.frame] < 0) {
          slot[cand.frame] = static_cast<int>(frames.size());
          frames.push_back(cand.frame);
          stopped.push_back(kInfiniteEffort);
          open.push_back(kInfiniteEffort);
        }
        double& best =
            cand.finger == kOpenString ? open[slot[cand.frame]] : stopped[slot[cand.frame]];
        best = std::min(best, cand.unary);
      }
      rest.assign(frames.size(), kInfiniteEffort);
    }
  };

  std::vector<double> h_;
};

// The search's queue. A* with a consistent estimate takes keys off in non-decreasing order,
// which a radix heap exploits: a key is filed under the highest bit in which it differs from
// the last key taken off (non-negative doubles order like their bit patterns), so a push is
// O(1) and an entry moves to a lower bucket at most 64 times in its life.
class MonotoneQueue {
 public:
  struct Entry {
    uint64_t key;
    int node;
  };

  void Push(double f, int node) {
    uint64_t key = 0;
    if (f > 0.0) std::memcpy(&key, &f, sizeof key);
    key = std::max(key, last_);  // rounding may put a successor a hair below its parent
    buckets_[Bucket(key)].push_back({key, node});
    ++size_;
  }
  bool Empty() const { return size_ == 0; }
  size_t size() const { return size_; }

  Entry Pop() {
    if (buckets_[0].empty()) {
      int i = 1;
      while (buckets_[i].empty()) ++i;
      uint64_t smallest = buckets_[i].front().key;
      for (const Entry& e : buckets_[i]) smallest = std::min(smallest, e.key);
      last_ = smallest;
      for (const Entry& e : buckets_[i]) buckets_[Bucket(e.key)].push_back(e);
      buckets_[i].clear();
    }
    const Entry top = buckets_[0].back();
    buckets_[0].pop_back();
    --size_;
    return top;
  }

 private:
  int Bucket(uint64_t key) const { return key == last_ ? 0 : 64 - __builtin_clzll(key ^ last_); }

  std::array<std::vector<Entry>, 65> buckets_;
  uint64_t last_ = 0;
  size_t size_ = 0;
};

std::vector<int> PathFromForward(const FingeringGraph& graph, const std::vector<int>& offsets,
                                 const std::vector<int>& back, int last) {
  const int n = graph.note_count();
  std::vector<int> path(n);
  path[n - 1] = last;
  for (int k = n - 1; k > 0; --k) path[k - 1] = back[offsets[k] + path[k]];
  return path;
}

void RequireFrames(const FingeringGraph& graph) {
  if (HighestSemitone(graph.model().violin) > 64) {
    throw std::invalid_argument("the fingerboard has more than 64 semitones");
  }
}

}  // namespace

Fingering FingeringOfPath(const FingeringGraph& graph, const std::vector<int>& path) {
  const int n = graph.note_count();
  if (static_cast<int>(path.size()) != n) {
    throw std::invalid_argument("path must have one candidate per note (" + std::to_string(n) +
                                "), got " + std::to_string(path.size()));
  }
  Fingering f;
  f.string.resize(n);
  f.finger.resize(n);
  f.position.resize(n);
  f.frame.resize(n);
  f.cost.resize(n);
  for (int k = 0; k < n; ++k) {
    if (path[k] < 0 || path[k] >= graph.candidate_count(k)) {
      throw std::out_of_range("path[" + std::to_string(k) + "] must lie in 0.." +
                              std::to_string(graph.candidate_count(k) - 1) + ", got " +
                              std::to_string(path[k]));
    }
    const Candidate& c = graph.candidate(k, path[k]);
    const int i = graph.order()[k];
    f.string[i] = c.string;
    f.finger[i] = c.finger;
    f.position[i] = c.position;
    f.frame[i] = c.frame;
    f.cost[i] = c.unary + (k > 0 ? graph.TransitionCost(k - 1, path[k - 1], path[k]) : 0.0);
    f.total_cost += f.cost[i];
  }
  return f;
}

Fingering SolveBestFirst(const FingeringGraph& graph, FingeringSummary* summary) {
  RequireFrames(graph);
  FingeringSummary s;
  s.candidates = graph.total_candidates();
  const int n = graph.note_count();
  if (n == 0) {
    s.status = FingeringStatus::kOptimal;
    s.total_cost = 0.0;
    if (summary) *summary = s;
    return {};
  }
  const std::vector<int> offsets = Offsets(graph);
  const FrameHeuristic h(graph, offsets);
  std::vector<double> g(offsets.back(), kInfiniteEffort);
  std::vector<int> parent(offsets.back(), -1);
  std::vector<uint8_t> closed(offsets.back(), 0);
  std::vector<int> note_of(offsets.back());
  for (int k = 0; k < n; ++k) {
    for (int c = offsets[k]; c < offsets[k + 1]; ++c) note_of[c] = k;
  }
  MonotoneQueue queue;
  s.lower_bound = kInfiniteEffort;
  for (int c = 0; c < graph.candidate_count(0); ++c) {
    const Candidate& cand = graph.candidate(0, c);
    const double estimate = cand.unary + h(c);
    if (estimate == kInfiniteEffort) continue;
    g[c] = cand.unary;
    queue.Push(estimate, c);
    ++s.nodes_generated;
    s.lower_bound = std::min(s.lower_bound, estimate);
  }
  int goal = -1;
  std::vector<double> step;
  while (!queue.Empty()) {
    s.peak_queue = std::max<int64_t>(s.peak_queue, static_cast<int64_t>(queue.size()));
    // A prefix is only put back on the queue with a smaller cost, which comes off first:
    // any other entry of a closed node is a duplicate.
    const MonotoneQueue::Entry top = queue.Pop();
    if (closed[top.node]) {
      ++s.duplicates_pruned;
      continue;
    }
    closed[top.node] = 1;
    ++s.nodes_expanded;
    const int k = note_of[top.node];
    if (k == n - 1) {
      goal = top.node;
      break;
    }
    const int a = top.node - offsets[k];
    step.resize(graph.candidate_count(k + 1));
    graph.StepCosts(k, a, step.data());
    const double g_top = g[top.node];
    double* g_next = &g[offsets[k + 1]];
    for (int b = 0; b < graph.candidate_count(k + 1); ++b) {
      // A closed node already has its least cost and an impossible step costs infinity:
      // neither passes this test.
      const double cost = g_top + step[b];
      if (!(cost < g_next[b])) continue;
      const int node = offsets[k + 1] + b;
      g_next[b] = cost;
      parent[node] = a;
      const double rest = h(node);
      if (rest == kInfiniteEffort) continue;  // the end cannot be reached from there
      queue.Push(cost + rest, node);
      ++s.nodes_generated;
    }
  }
  if (goal < 0) {
    s.status = FingeringStatus::kInfeasible;
    if (summary) *summary = s;
    return {};
  }
  const std::vector<int> path = PathFromForward(graph, offsets, parent, goal - offsets[n - 1]);
  Fingering result = FingeringOfPath(graph, path);
  s.peak_memory_bytes = static_cast<int64_t>(offsets.size() * sizeof(int) +
                                             g.size() * (sizeof(double) * 2 + sizeof(int) * 2 + 1) +
                                             s.peak_queue * sizeof(MonotoneQueue::Entry));
  s.status = FingeringStatus::kOptimal;
  s.total_cost = result.total_cost;
  if (summary) *summary = s;
  return result;
}

Fingering SolveDynamicProgramming(const FingeringGraph& graph, FingeringSummary* summary) {
  FingeringSummary s;
  s.candidates = graph.total_candidates();
  const int n = graph.note_count();
  if (n == 0) {
    s.status = FingeringStatus::kOptimal;
    s.total_cost = 0.0;
    if (summary) *summary = s;
    return {};
  }
  const std::vector<int> offsets = Offsets(graph);
  const Pass fw = ForwardPass(graph, offsets);
  s.nodes_expanded = offsets.back();
  s.peak_memory_bytes = static_cast<int64_t>(offsets.size() * sizeof(int) +
                                             fw.cost.size() * (sizeof(double) + sizeof(int)));
  int last = -1;
  double best = kInfiniteEffort;
  for (int c = 0; c < graph.candidate_count(n - 1); ++c) {
    if (fw.cost[offsets[n - 1] + c] < best) {
      best = fw.cost[offsets[n - 1] + c];
      last = c;
    }
  }
  if (last < 0) {
    s.status = FingeringStatus::kInfeasible;
    if (summary) *summary = s;
    return {};
  }
  Fingering result = FingeringOfPath(graph, PathFromForward(graph, offsets, fw.link, last));
  s.status = FingeringStatus::kOptimal;
  s.lower_bound = best;
  s.total_cost = result.total_cost;
  if (summary) *summary = s;
  return result;
}

std::vector<std::vector<Alternative>> PlacementAlternatives(const FingeringGraph& graph) {
  const int n = graph.note_count();
  const std::vector<int> offsets = Offsets(graph);
  const Pass fw = ForwardPass(graph, offsets);
  const Pass bw = BackwardPass(graph, offsets);
  std::vector<std::vector<Alternative>> result(n);
  for (int k = 0; k < n; ++k) {
    std::vector<Alternative>& list = result[graph.order()[k]];
    std::vector<int> labels;
    for (int c = 0; c < graph.candidate_count(k); ++c) {
      const double total = fw.cost[offsets[k] + c] + bw.cost[offsets[k] + c];
      if (total == kInfiniteEffort) continue;
      const Candidate& cand = graph.candidate(k, c);
      const int label = LabelOf(cand);
      const auto seen = std::find(labels.begin(), labels.end(), label);
      if (seen == labels.end()) {
        labels.push_back(label);
        list.push_back({{cand.string, cand.finger, cand.position}, cand.frame, total});
      } else if (total < list[seen - labels.begin()].total_cost) {
        list[seen - labels.begin()].frame = cand.frame;
        list[seen - labels.begin()].total_cost = total;
      }
    }
    std::stable_sort(list.begin(), list.end(), [](const Alternative& a, const Alternative& b) {
      return a.total_cost < b.total_cost;
    });
  }
  return result;
}

std::vector<Fingering> KBestFingerings(const FingeringGraph& graph, int k_best) {
  if (k_best < 1) throw std::invalid_argument("k must be >= 1, got " + std::to_string(k_best));
  const int n = graph.note_count();
  if (n == 0) return {Fingering{}};
  const std::vector<int> offsets = Offsets(graph);
  const Pass bw = BackwardPass(graph, offsets);

  // A part of the solution space (Lawler): notes 0 .. m - 1 keep the labels of found path
  // `parent`, note m avoids the labels `excluded`, the rest is free. `cost` is its optimum.
  struct Part {
    double cost;
    int parent;  // index into `paths`, -1 for the whole space
    int m;
    std::vector<int> excluded;
  };
  const auto costlier = [](const Part& a, const Part& b) { return a.cost > b.cost; };
  std::priority_queue<Part, std::vector<Part>, decltype(costlier)> parts(costlier);
  std::vector<std::vector<int>> paths;

  // Forward costs restricted to a prefix of labels, advanced one note at a time:
  // fwd[c] = cheapest way to reach candidate c of note j with notes 0 .. j - 1 following the
  // labels; back[offsets[j] + c] = its predecessor.
  std::vector<double> fwd, next_fwd;
  std::vector<int> back(offsets.back(), -1);
  const auto start = [&]() {
    fwd.assign(graph.candidate_count(0), kInfiniteEffort);
    for (int c = 0; c < graph.candidate_count(0); ++c) fwd[c] = graph.candidate(0, c).unary;
  };
  std::vector<double> step;
  const auto advance = [&](int j, int label) {
    next_fwd.assign(graph.candidate_count(j + 1), kInfiniteEffort);
    step.resize(graph.candidate_count(j + 1));
    for (int a = 0; a < graph.candidate_count(j); ++a) {
      if (fwd[a] == kInfiniteEffort || LabelOf(graph.candidate(j, a)) != label) continue;
      graph.StepCosts(j, a, step.data());
      for (int b = 0; b < graph.candidate_count(j + 1); ++b) {
        const double cost = fwd[a] + step[b];
        if (cost < next_fwd[b]) {
          next_fwd[b] = cost;
          back[offsets[j + 1] + b] = a;
        }
      }
    }
    fwd.swap(next_fwd);
  };
  // The best allowed candidate at note j given fwd: (total cost, candidate).
  const auto best_at = [&](int j, const std::vector<int>& excluded) {
    std::pair<double, int> best{kInfiniteEffort, -1};
    for (int c = 0; c < graph.candidate_count(j); ++c) {
      const int label = LabelOf(graph.candidate(j, c));
      if (std::find(excluded.begin(), excluded.end(), label) != excluded.end()) continue;
      const double total = fwd[c] + bw.cost[offsets[j] + c];
      if (total < best.first) best = {total, c};
    }
    return best;
  };

  start();
  const double optimum = best_at(0, {}).first;
  if (optimum < kInfiniteEffort) parts.push({optimum, -1, 0, {}});
  std::vector<Fingering> result;
  while (!parts.empty() && static_cast<int>(result.size()) < k_best) {
    const Part part = parts.top();
    parts.pop();
    // The part's best path: its labelled prefix, its best candidate at m, then the backward
    // pass's continuation.
    start();
    for (int j = 0; j < part.m; ++j) advance(j, LabelOf(graph.candidate(j, paths[part.parent][j])));
    std::vector<int> path(n, -1);
    path[part.m] = best_at(part.m, part.excluded).second;
    for (int j = part.m; j > 0; --j) path[j - 1] = back[offsets[j] + path[j]];
    for (int j = part.m; j + 1 < n; ++j) path[j + 1] = bw.link[offsets[j] + path[j]];
    result.push_back(FingeringOfPath(graph, path));
    paths.push_back(path);
    if (static_cast<int>(result.size()) == k_best) break;
    // Partition the rest of the part: agree with this path on notes m .. j - 1, differ at j.
    const int found = static_cast<int>(paths.size()) - 1;
    for (int j = part.m; j < n; ++j) {
      Part child{0.0, found, j, j == part.m ? part.excluded : std::vector<int>{}};
      child.excluded.push_back(LabelOf(graph.candidate(j, path[j])));
      child.cost = best_at(j, child.excluded).first;
      if (child.cost < kInfiniteEffort) parts.push(std::move(child));
      if (j + 1 < n) advance(j, LabelOf(graph.candidate(j, path[j])));
    }
  }
  return result;
}

}  // namespace violinhand

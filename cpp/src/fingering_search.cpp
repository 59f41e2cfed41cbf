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
    double* next = fw.cost.data() + offsets[k + 1];  // one past the end when k + 1 has none
    int* back = fw.link.data() + offsets[k + 1];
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
    const double* rest = bw.cost.data() + offsets[k + 1];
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

// The search's queue: a 4-ary min-heap of nodes that knows where each node sits, so that a
// node found again more cheaply moves up in place instead of entering twice (decrease-key).
// Keys and the nodes they belong to lie in arrays of their own, so that choosing among four
// children reads one run of keys.
class NodeQueue {
 public:
  struct Entry {
    double key;
    int node;
    int note;
  };
  explicit NodeQueue(int nodes) : where_(nodes, -1) {}

  /// Inserts `node` (of note `note`) with `key`, or lowers its key if it is already queued.
  /// False for a node already taken off: it had its least key (only rounding can undercut it).
  bool Push(double key, int node, int note) {
    const int where = where_[node];
    if (where == kTaken) return false;
    size_t i = static_cast<size_t>(where);
    if (where < 0) {
      if (size_ == keys_.size()) {
        keys_.resize(2 * size_ + 1);
        items_.resize(2 * size_ + 1);
      }
      i = size_++;
      items_[i] = {node, note};
    }
    SiftUp(i, key);
    return true;
  }
  bool Empty() const { return size_ == 0; }
  size_t size() const { return size_; }

  Entry Pop() {
    const Entry top = {keys_[0], items_[0].node, items_[0].note};
    where_[top.node] = kTaken;
    --size_;
    if (size_ > 0) SiftDown(keys_[size_], items_[size_]);
    return top;
  }

 private:
  struct Item {
    int node;
    int note;  // the node's note, so that a pop need not look it up
  };
  // (Positions are unsigned, so that their arithmetic needs no sign extension.)
  void Place(size_t i, double key, const Item& item) {
    keys_[i] = key;
    items_[i] = item;
    where_[item.node] = static_cast<int>(i);
  }
  // Moves the item at i, with its new `key`, up to its place.
  void SiftUp(size_t i, double key) {
    const Item item = items_[i];
    while (i > 0) {
      const size_t parent = (i - 1) / 4;
      if (!(key < keys_[parent])) break;
      Place(i, keys_[parent], items_[parent]);
      i = parent;
    }
    Place(i, key, item);
  }
  // Puts `item` with `key` at the root, then down to its place.
  void SiftDown(double key, Item item) {
    const double* keys = keys_.data();
    size_t i = 0;
    size_t first = 1;
    // While there are four children: the smaller of two pairs, chosen by arithmetic on the
    // comparisons (which child wins is as good as random: a branch would be mispredicted
    // half the time).
    for (; first + 4 <= size_; first = 4 * i + 1) {
      const double* child = keys + first;
      const size_t low = child[1] < child[0];
      const double low_key = std::min(child[0], child[1]);
      const size_t high = 2 + (child[3] < child[2]);
      const double high_key = std::min(child[2], child[3]);
      const size_t take_high = -static_cast<size_t>(high_key < low_key);
      const double best_key = std::min(low_key, high_key);
      if (!(best_key < key)) break;
      const size_t best = first + (low ^ ((low ^ high) & take_high));
      Place(i, best_key, items_[best]);
      i = best;
    }
    if (first < size_ && first + 4 > size_) {
      size_t best = first;
      for (size_t c = first + 1; c < size_; ++c) {
        if (keys[c] < keys[best]) best = c;
      }
      if (keys[best] < key) {
        Place(i, keys[best], items_[best]);
        i = best;
      }
    }
    Place(i, key, item);
  }

  static constexpr int kTaken = -2;  // where_ of a node taken off for good
  std::vector<double> keys_;
  std::vector<Item> items_;
  size_t size_ = 0;
  std::vector<int> where_;
};

std::vector<int> PathFromForward(const FingeringGraph& graph, const std::vector<int>& offsets,
                                 const std::vector<int>& back, int last) {
  const int n = graph.note_count();
  std::vector<int> path(n);
  path[n - 1] = last;
  for (int k = n - 1; k > 0; --k) path[k - 1] = back[offsets[k] + path[k]];
  return path;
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

namespace {

// A solve's frame: `solve(summary)` runs on a graph with notes and returns its fingering ({}
// when infeasible); a graph without notes has the empty fingering, optimal at no cost. The
// summary, if asked for, is filled either way.
template <typename Solve>
Fingering Solved(const FingeringGraph& graph, FingeringSummary* summary, Solve solve) {
  FingeringSummary s;
  s.candidates = graph.total_candidates();
  Fingering result;
  if (graph.note_count() == 0) {
    s.status = FingeringStatus::kOptimal;
    s.total_cost = 0.0;
  } else {
    result = solve(s);
  }
  if (summary) *summary = s;
  return result;
}

// Relative margin over rounding in the search's test that an expansion cannot improve any
// node: far above the few ulps by which the sums it compares can be off, far below any
// effort the model tells apart.
constexpr double kRoundingMargin = 1e-12;

}  // namespace

Fingering SolveBestFirst(const FingeringGraph& graph, FingeringSummary* summary) {
  return Solved(graph, summary, [&](FingeringSummary& s) -> Fingering {
    const int n = graph.note_count();
    const std::vector<int> offsets = Offsets(graph);
    std::vector<double> g(offsets.back(), kInfiniteEffort);
    std::vector<int> parent(offsets.back(), -1);
    // Per run of candidates (one note, string and finger) and per note and string: the
    // largest g(b) - unary(b) over their candidates b (infinite while one is unreached), or
    // more (an open string's run keeps its value where a step reached only some). No
    // step onto a run costs less than its target's unary effort plus the step's lower bound
    // for the run (for the string: Step::OnString), so a prefix whose cost plus that bound
    // reaches the largest difference makes none of them cheaper: that part of its expansion
    // is skipped, the string whole before its runs. Prefixes come off the queue cheapest
    // first, so late ones often are.
    std::vector<double> no_gain_on_string(static_cast<size_t>(n) * kStringCount, kInfiniteEffort);
    std::vector<double> no_gain_on_run(graph.first_run(n - 1, kStringCount), kInfiniteEffort);
    // (An infinite least skips all but the unreached, whose steps cost infinity anyway.)
    const auto no_gain = [](double least, double largest) {
      return largest < least * (1.0 - kRoundingMargin);
    };
    NodeQueue queue(offsets.back());
    s.initial_cost = kInfiniteEffort;
    for (int c = 0; c < graph.candidate_count(0); ++c) {
      g[c] = graph.candidate(0, c).unary;
      queue.Push(g[c], c, 0);
      ++s.nodes_generated;
      s.initial_cost = std::min(s.initial_cost, g[c]);
    }
    int goal = -1;
    while (!queue.Empty()) {
      s.peak_queue = std::max<int64_t>(s.peak_queue, static_cast<int64_t>(queue.size()));
      // Each state is on the queue once, and comes off with its least cost as its key.
      const NodeQueue::Entry top = queue.Pop();
      ++s.nodes_expanded;
      const int k = top.note;
      if (k == n - 1) {
        goal = top.node;
        break;
      }
      const double g_top = top.key;
      const int a = top.node - offsets[k];
      const FingeringGraph::Step from(graph, k, a);
      const int first = offsets[k + 1];
      const double* unary_next = graph.unary_efforts(k + 1);
      double* const string_largest = no_gain_on_string.data() + (k + 1) * kStringCount;
      int generated = 0;
      int end_run = graph.first_run(k + 1, 0);
      for (int string = 0; string < kStringCount; ++string) {
        const int first_run = end_run;
        end_run = graph.first_run(k + 1, string + 1);
        if (first_run == end_run) continue;
        const FingeringGraph::Step::OnString on = from.Terms(string);
        if (no_gain(g_top + on.bound, string_largest[string])) continue;
        double largest = -kInfiniteEffort;
        for (int r = first_run; r < end_run; ++r) {
          const FingeringGraph::Run& run = graph.run(r);
          if (!no_gain(g_top + from.LowerBound(run, on), no_gain_on_run[r])) {
            const int node = first + run.begin;  // of the run's first candidate
            double* g_next = g.data() + node;
            int* parent_next = parent.data() + node;
            const double* unary = unary_next + run.begin;
            double run_largest = -kInfiniteEffort;
            const bool all = from.VisitRunCosts<false>(run, [&](int b, double step) {
              // A prefix ending in the same state as a cheaper one is a duplicate: the rest of
              // the cost depends on the state alone. (An impossible step costs infinity: never
              // cheaper.)
              const double cost = g_top + step;
              if (cost < g_next[b] && queue.Push(cost, node + b, k + 1)) {
                g_next[b] = cost;
                parent_next[b] = a;
                ++generated;
              }
              run_largest = std::max(run_largest, g_next[b] - unary[b]);
            });
            // Candidates left out kept their g: the run's former largest covers them.
            no_gain_on_run[r] = all ? run_largest : std::max(run_largest, no_gain_on_run[r]);
          }
          largest = std::max(largest, no_gain_on_run[r]);
        }
        string_largest[string] = largest;
      }
      // Every candidate of the next note that this prefix did not reach more cheaply is a
      // duplicate (or impossible), whether pruned by a bound or compared one by one.
      s.nodes_generated += generated;
      s.duplicates_pruned += graph.candidate_count(k + 1) - generated;
    }
    if (goal < 0) {
      s.status = FingeringStatus::kInfeasible;
      return {};
    }
    const std::vector<int> path = PathFromForward(graph, offsets, parent, goal - offsets[n - 1]);
    Fingering result = FingeringOfPath(graph, path);
    // Per node: cost, parent, queue slot; per note its offset; per run its bound; the queue.
    const size_t bounds = no_gain_on_string.size() + no_gain_on_run.size();
    s.peak_memory_bytes = static_cast<int64_t>(offsets.size() * sizeof(int) +
                                               bounds * sizeof(double) +
                                               g.size() * (sizeof(double) + sizeof(int) * 2) +
                                               s.peak_queue * sizeof(NodeQueue::Entry));
    s.status = FingeringStatus::kOptimal;
    s.total_cost = result.total_cost;
    return result;
  });
}

Fingering SolveDynamicProgramming(const FingeringGraph& graph, FingeringSummary* summary) {
  return Solved(graph, summary, [&](FingeringSummary& s) -> Fingering {
    const int n = graph.note_count();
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
      return {};
    }
    Fingering result = FingeringOfPath(graph, PathFromForward(graph, offsets, fw.link, last));
    s.status = FingeringStatus::kOptimal;
    s.initial_cost = *std::min_element(fw.cost.begin(), fw.cost.begin() + graph.candidate_count(0));
    s.total_cost = result.total_cost;
    return result;
  });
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

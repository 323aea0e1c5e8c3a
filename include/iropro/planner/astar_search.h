#pragma once
// A*: expands states in order of f = g + h (g = steps from the initial state), so with an
// admissible h the first goal state taken out of the open list ends a shortest plan. States
// reached again by a shorter path are reopened (LM-cut is admissible but not consistent).
// Weighted (f = g + w h) and bounded (only plans shorter than a bound) for plan improvement.
//
// Ties are broken without anything that varies between runs: lower h first (the state closer to
// the goal by the estimate), then the state generated last (depth first among equals, which
// reaches the goal layer of f quickly), and successors are generated in operator order. The same
// task text therefore always gives the same plan.
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

#include "iropro/planner/search_engine.h"
#include "iropro/planner/state_registry.h"
#include "iropro/planner/successor_generator.h"

namespace iropro {
namespace planner {

class AStarSearch : public SearchEngine {
 public:
  AStarSearch(const GroundTask& task, Heuristic& heuristic, SearchLimits& limits);

  SearchStatus search() override;
  std::string name() const override;

  /// f = g + weight * h (1: A*; more: weighted A*, quicker and at most `weight` times too long
  /// with an admissible h).
  void setWeight(int weight) { weight_ = weight; }
  /// Only plans shorter than `bound` steps: states with g + (admissible ? h : min(h, 1)) >= bound
  /// are pruned, so running out of states proves that no shorter plan exists.
  void setBound(int bound, bool admissible) {
    bound_ = bound;
    bound_admissible_ = admissible;
  }

  /// Every plan has at least this many steps: the highest f expanded so far (valid also after a
  /// limit interrupted the search; after kSolved it is the plan's length).
  int lowerBound() const { return lower_bound_; }
  /// States whose g was lowered after they had been expanded.
  uint64_t reopened() const { return reopened_; }

 private:
  struct OpenEntry {
    int f, h;
    uint64_t seq;  // generation order
    uint32_t id;
    int g;
    // std::priority_queue pops the largest: "larger" = worse.
    bool operator<(const OpenEntry& o) const {
      if (f != o.f) return f > o.f;
      if (h != o.h) return h > o.h;
      return seq < o.seq;
    }
  };

  void extractPlan(uint32_t goal_id);
  bool pruned(int g, int h) const {
    if (bound_ == std::numeric_limits<int>::max()) return false;
    return g + (bound_admissible_ ? h : (h > 0 ? 1 : 0)) >= bound_;
  }

  StateRegistry registry_;
  SuccessorGenerator successors_;
  std::vector<uint32_t> parent_;
  std::vector<int> via_, g_, h_;
  std::vector<char> closed_;
  std::priority_queue<OpenEntry> open_;
  std::vector<int> applicable_;
  std::vector<StateWord> scratch_;
  uint64_t seq_ = 0, reopened_ = 0;
  int lower_bound_ = 0;
  int weight_ = 1;
  int bound_ = std::numeric_limits<int>::max();
  bool bound_admissible_ = false;
};

}  // namespace planner
}  // namespace iropro

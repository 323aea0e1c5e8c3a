#pragma once
// Greedy best-first search on several heuristics at once, as LAMA's first iteration runs it
// (h_FF and the landmark count): one open list per heuristic, ordered by its value, plus one per
// heuristic holding only the successors reached by a preferred operator (the union of what the
// heuristics prefer). The lists take turns; whenever any heuristic reaches a value better than
// all before, the preferred lists get `preferred_boost` extra turns. Evaluation is deferred: a
// successor enters the lists with its parent's values and is evaluated when first taken out.
// Complete: running out of states proves the task unsolvable (a dead end needs a heuristic that
// says so soundly, as h_FF does).
#include <cstdint>
#include <vector>

#include "iropro/planner/bucket_queue.h"
#include "iropro/planner/search_engine.h"
#include "iropro/planner/state_registry.h"
#include "iropro/planner/successor_generator.h"

namespace iropro {
namespace planner {

class LazyMultiQueueSearch : public SteppableSearch {
 public:
  /// heuristics[0] is the one SearchEngine::evaluate and the statistics' initial_h refer to.
  LazyMultiQueueSearch(const GroundTask& task, std::vector<Heuristic*> heuristics, SearchLimits& limits);

  void begin() override;
  bool step(uint64_t expansions) override;
  std::string name() const override;
  uint64_t work() const override;

  void setPreferredBoost(int boost) { boost_ = boost; }
  void setUsePreferred(bool on) { use_preferred_ = on; }

 private:
  struct Entry {
    uint32_t parent;
    int op;
  };
  struct Queue {
    BucketQueue<Entry> open;
    int priority = 0;
    int heuristic = 0;
    bool preferred = false;
  };

  void expand(uint32_t id, const std::vector<int>& h);
  /// Every heuristic's value of `s` into h_; false at the first that calls it a dead end.
  bool evaluateAll(const StateWord* s);
  void extractPlan(uint32_t goal_id);

  std::vector<Heuristic*> heuristics_;
  int boost_ = 1000;
  bool use_preferred_ = true;
  StateRegistry registry_;
  SuccessorGenerator successors_;
  std::vector<uint32_t> parent_;
  std::vector<int> via_;
  std::vector<Queue> queues_;
  std::vector<int> best_h_;
  std::vector<int> applicable_;
  std::vector<uint32_t> preferred_mark_;
  uint32_t mark_ = 0;
  std::vector<StateWord> scratch_;
  std::vector<int> h_;
};

}  // namespace planner
}  // namespace iropro

#pragma once
// Greedy best-first search on h with helpful operators preferred; complete, so when it runs out of
// states the task is proved unsolvable. Evaluation is deferred (as in Fast Downward's lazy search):
// successors enter the open lists with their parent's value and are evaluated only when taken
// out, which saves most evaluations when states have many successors. Two open lists alternate,
// one with every successor and one with those reached by a helpful operator; the helpful list gets
// `preferred_boost` extra turns whenever the best h so far improves.
#include <cstdint>
#include <vector>

#include "iropro/planner/bucket_queue.h"
#include "iropro/planner/search_engine.h"
#include "iropro/planner/state_registry.h"
#include "iropro/planner/successor_generator.h"

namespace iropro {
namespace planner {

class GreedyBestFirstSearch : public SearchEngine {
 public:
  GreedyBestFirstSearch(const GroundTask& task, Heuristic& heuristic, SearchLimits& limits);

  SearchStatus search() override;
  std::string name() const override { return "greedy best-first search"; }

  void setPreferredBoost(int boost) { boost_ = boost; }
  void setUseHelpful(bool on) { use_helpful_ = on; }

 private:
  struct Entry {
    uint32_t parent;
    int op;
  };
  void expand(uint32_t id, int h, int& best_h);
  void extractPlan(uint32_t goal_id);

  int boost_ = 1000;
  bool use_helpful_ = true;
  StateRegistry registry_;
  SuccessorGenerator successors_;
  std::vector<uint32_t> parent_;
  std::vector<int> via_;
  BucketQueue<Entry> open_all_, open_helpful_;
  int priority_all_ = 0, priority_helpful_ = 0;
  std::vector<int> applicable_;
  std::vector<uint32_t> helpful_mark_;
  uint32_t mark_ = 0;
  std::vector<StateWord> scratch_;
};

}  // namespace planner
}  // namespace iropro

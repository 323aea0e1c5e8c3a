#pragma once
// h_FF: the length of a relaxed plan (deletes ignored) extracted from a relaxed planning graph, and
// FF's helpful actions: the applicable operators that add a fact the relaxed plan needs at layer 1.
//
// The graph is built layer by layer with one counter per operator (unsatisfied preconditions), and
// only the part reachable from the state is touched: per-state arrays are reset lazily by
// stamping, so an evaluation costs what it visits, not the size of the task. Construction stops at
// the first layer holding every goal. Extraction walks the layers downwards, choosing for each
// open goal the achiever from the layer below with the easiest preconditions (sum of their
// levels), and marks the achiever's adds as true at the layer above it, so that one operator serves
// every goal of that layer it adds.
#include <cstdint>
#include <vector>

#include "iropro/planner/ground_task.h"
#include "iropro/planner/heuristic.h"

namespace iropro {
namespace planner {

class FFHeuristic : public Heuristic {
 public:
  explicit FFHeuristic(const GroundTask& task);

  int evaluate(const StateWord* state) override;
  const std::vector<int>& helpfulOperators() const override { return helpful_; }
  void setGoal(const std::vector<int>& goal_facts) override;
  std::string name() const override { return "h_FF"; }
  uint64_t work() const override { return work_; }

  /// Operators of the relaxed plan found by the last evaluate(), from the goal backwards.
  const std::vector<int>& relaxedPlan() const { return relaxed_plan_; }
  /// Turns helpful-operator collection on or off (saves a little time when unused).
  void setComputeHelpful(bool on) { compute_helpful_ = on; }

 private:
  // The hot per-evaluation data of an operator or fact in one place (one cache line holds four
  // of either): the graph construction touches each of them a few times.
  struct OpNode {
    uint32_t stamp;   // == stamp_: counter and level are valid for this evaluation
    int32_t level;    // layer at which all preconditions are reached
    int16_t counter;  // preconditions not yet reached
    int16_t num_pre;
    int32_t add_begin;  // adds: add_data_[add_begin .. next operator's add_begin)
  };
  struct FactNode {
    uint32_t stamp;      // == stamp_: level is valid
    int32_t level;       // first layer holding the fact
    int32_t user_begin;  // operators with it as a precondition: users_[user_begin .. user_end)
    int32_t user_end;
  };

  bool reached(int f) const { return facts_[f].stamp == stamp_; }
  bool opReached(int o) const { return ops_[o].stamp == stamp_ && ops_[o].counter == 0; }
  void nextStamp();
  int extractRelaxedPlan(int top_level);
  void collectHelpful();

  const GroundTask& task_;
  int words_;
  std::vector<OpNode> ops_;
  std::vector<FactNode> facts_;
  std::vector<int> users_;     // fact -> operators having it as a precondition (by FactNode range)
  std::vector<int> add_data_;  // operator -> its adds (by OpNode range)
  IdLists add_of_;             // fact -> operators adding it
  std::vector<int> no_pre_ops_;
  std::vector<int> goal_;
  std::vector<char> is_goal_;
  bool compute_helpful_ = true;
  uint64_t work_ = 0;

  // Per evaluation, valid where the stamp matches.
  uint32_t stamp_ = 0;
  std::vector<uint32_t> goal_stamp_, mark_stamp_, used_stamp_, helpful_stamp_;
  std::vector<int> mark_level_;
  std::vector<int> layer_, next_layer_;
  std::vector<std::vector<int>> goals_at_;
  std::vector<int> helpful_, relaxed_plan_;
  uint32_t check_stamp_ = 0;
  std::vector<uint32_t> avail_mark_, gone_mark_;
  std::vector<int> by_level_;
};

}  // namespace planner
}  // namespace iropro

#pragma once
// Enforced hill-climbing as FF runs it: from the current state, a breadth-first search over the
// successors reached by helpful operators only, until a state with a strictly better heuristic
// value turns up; the path to it is committed and the search restarts from there. Fast on most
// benchmarks, but incomplete: helpful-operator pruning and commitment can miss every plan, and then
// search() returns kFailed (a complete search must take over).
#include <vector>

#include "iropro/planner/ff_heuristic.h"
#include "iropro/planner/search_engine.h"
#include "iropro/planner/state_registry.h"
#include "iropro/planner/successor_generator.h"

namespace iropro {
namespace planner {

class EnforcedHillClimbing : public SearchEngine {
 public:
  EnforcedHillClimbing(const GroundTask& task, Heuristic& heuristic, SearchLimits& limits);

  SearchStatus search() override;
  std::string name() const override { return "enforced hill-climbing"; }

  /// Breadth-first over all applicable operators instead of the helpful ones (off by default).
  void setUseAllOperators(bool all) { use_all_ = all; }
  /// Stages of goals to reach one after the other (see GoalAgenda); empty = the whole goal at once.
  void setGoalAgenda(std::vector<std::vector<int>> stages) { agenda_ = std::move(stages); }
  /// Gives up (kFailed) when one breadth-first escape from a plateau needs more than this many
  /// evaluations; 0 = never (FF's behaviour). A plateau that large is better left to the
  /// complete search, which does not restart its open list at every step.
  void setPlateauLimit(uint64_t evaluations) { plateau_limit_ = evaluations; }
  /// When the breadth-first search over helpful operators runs out of states, run it once more
  /// from the same state over all applicable operators and without added-goal-deletion pruning
  /// before giving up (on by default; FF gives up right away).
  void setRetryWithAllOperators(bool on) { retry_all_ = on; }
  /// FF's added-goal-deletion pruning (on by default): a successor reached by an operator that
  /// adds a goal fact is dropped when the relaxed plan from it deletes that goal again, since the
  /// goal was then achieved too early. Needs a heuristic that is an FFHeuristic.
  void setAddedGoalDeletion(bool on) { added_goal_deletion_ = on; }

 private:
  /// Breadth-first from current_ (value h_start, operators current_ops_) to a better state;
  /// appends the path to plan_ and leaves the better state in current_. False if none exists.
  bool improve(int h_start, int& h_better);

  /// The operators to try from a state just evaluated: helpful ones, or all applicable.
  void collectOperators(const StateWord* s, std::vector<int>& out);

  /// Hill-climbs from current_ until the stage's goals hold.
  SearchStatus climb(size_t stage, size_t stages);
  bool stageDone(const StateWord* s) const;
  /// True when `op` adds a goal fact that the last relaxed plan deletes.
  bool deletesAddedGoal(int op);

  uint64_t plateau_limit_ = 0;
  bool retry_all_ = true;
  uint64_t full_retries_ = 0;
  bool plateau_too_large_ = false;
  bool use_all_ = false;
  bool added_goal_deletion_ = true;
  std::vector<std::vector<int>> agenda_;
  std::vector<int> stage_goal_;
  std::vector<char> is_goal_;  // of the current stage
  std::vector<uint32_t> deleted_mark_;
  uint32_t mark_ = 0;
  uint64_t pruned_ = 0;  // successors dropped by added-goal deletion
  StateRegistry registry_;
  SuccessorGenerator successors_;
  std::vector<StateWord> current_, scratch_;
  // Per breadth-first run, indexed by registry id.
  std::vector<uint32_t> parent_;
  std::vector<int> via_;
  std::vector<uint32_t> ops_start_;  // the node's operators to try: ops_[start[i] .. start[i+1])
  std::vector<int> ops_;
  std::vector<int> current_ops_, succ_ops_;
  const FFHeuristic* ff_;  // the heuristic, when it is h_FF (added-goal deletion needs its relaxed plan)
};

}  // namespace planner
}  // namespace iropro

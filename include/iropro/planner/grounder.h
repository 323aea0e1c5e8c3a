#pragma once
// Grounding: from action schemas over objects to the operators that can matter. Static predicates
// (in no effect) are evaluated away against :init; a relaxed-reachability fixpoint instantiates
// only the actions whose positive preconditions can all become true, joining each newly reached
// fact with the facts reached before it (semi-naive, so no instance is searched for twice); the
// compiled task is then pruned once more with negative preconditions taken into account, and
// backwards to the operators that can contribute to the goal. What could not be reached is kept as
// hint material: goal facts that can never hold, and actions that can never be applied (with why).
#include <memory>
#include <string>
#include <vector>

#include "iropro/planner/ground_task.h"
#include "iropro/planner/lifted_task.h"
#include "iropro/planner/search_limits.h"

namespace iropro {
namespace planner {

struct GroundingStatistics {
  int static_predicates = 0;
  int reachable_atoms = 0;       ///< fluent atoms reachable ignoring negative preconditions
  int instantiated_actions = 0;  ///< ground actions of that over-approximation
  int reachable_operators = 0;   ///< ... still reachable with negative preconditions
  int facts = 0;                 ///< facts of the final task
  int operators = 0;             ///< operators of the final task (relevant to the goal)
  double seconds = 0;
};

struct GroundingResult {
  /// The task to search; null when some goal fact is relaxed-unreachable (proved unsolvable).
  std::shared_ptr<const GroundTask> task;
  std::vector<std::string> unreachable_goals;   ///< "(on obj1 posB)"
  std::vector<std::string> impossible_actions;  ///< "move-vacuum: no object of type cube"
  GroundingStatistics stats;
};

class Grounder {
 public:
  explicit Grounder(std::shared_ptr<const LiftedTask> task);
  ~Grounder();
  /// Budgets to respect while grounding (optional; not owned).
  void setLimits(SearchLimits* limits) { limits_ = limits; }
  /// Turns off the backwards relevance pruning (tests count every reachable operator with it).
  void setPruneIrrelevant(bool prune) { prune_irrelevant_ = prune; }
  GroundingResult ground();

 private:
  std::shared_ptr<const LiftedTask> task_;
  SearchLimits* limits_ = nullptr;
  bool prune_irrelevant_ = true;
};

}  // namespace planner
}  // namespace iropro

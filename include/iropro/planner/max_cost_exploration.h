#pragma once
// The h_max exploration that both admissible heuristics (HMaxHeuristic, LmCutHeuristic) rest on:
// with operator costs given per call, the cost of a fact from a state is the cheapest way to
// reach it in the delete relaxation when an operator costs its own cost plus its most expensive
// precondition (not their sum). Dijkstra over facts with a bucket queue (costs are small ints).
//
// Two artificial facts make the structure uniform: "true" (in every state; the precondition of
// operators that have none) and "goal", added by an artificial goal operator (cost 0) whose
// preconditions are the goal facts. The cost of "goal" is h_max. Each reached operator remembers
// its supporter: the precondition whose cost was the maximum (the last one to be reached, which
// makes the choice deterministic and the same as Fast Downward's).
#include <cstdint>
#include <limits>
#include <vector>

#include "iropro/planner/ground_task.h"
#include "iropro/planner/state_registry.h"

namespace iropro {
namespace planner {

class MaxCostExploration {
 public:
  static constexpr int kUnreached = std::numeric_limits<int>::max();

  explicit MaxCostExploration(const GroundTask& task);

  /// The goal operator's preconditions (the task's goal until called).
  void setGoal(const std::vector<int>& goal_facts);

  /// Explores from `state` with `op_cost` (one entry per operator, goalOp() included). Stops
  /// early once the goal fact is settled when `stop_at_goal` (enough for h_max; LM-cut needs the
  /// whole exploration).
  void explore(const StateWord* state, const std::vector<int>& op_cost, bool stop_at_goal);

  int numFacts() const { return num_facts_; }
  int numOperators() const { return num_ops_; }
  int trueFact() const { return num_facts_ - 2; }
  int goalFact() const { return num_facts_ - 1; }
  int goalOp() const { return num_ops_ - 1; }

  /// After explore(): cost of a fact, kUnreached if the relaxation cannot reach it.
  int factCost(int f) const { return fact_cost_[size_t(f)]; }
  bool opReached(int op) const { return unsatisfied_[size_t(op)] == 0; }
  /// The precondition of a reached operator with the highest cost.
  int supporter(int op) const { return supporter_[size_t(op)]; }

  IdRange preconditions(int op) const { return pre_[op]; }
  IdRange adds(int op) const { return add_[op]; }
  IdRange achievers(int fact) const { return achievers_[fact]; }
  IdRange preconditionOf(int fact) const { return pre_of_[fact]; }

 private:
  void push(int fact, int cost);

  const GroundTask& task_;
  int num_facts_, num_ops_;
  IdLists pre_, add_, achievers_, pre_of_;
  std::vector<int> fact_cost_;
  std::vector<int> unsatisfied_;
  std::vector<int> supporter_;
  std::vector<std::vector<int>> buckets_;
};

}  // namespace planner
}  // namespace iropro

#pragma once
// Admissible estimates (never above the length of a shortest plan), for the optimal search.
//
// HMaxHeuristic: h_max, the cost of the most expensive goal fact in the delete relaxation when
// reaching a set of facts costs as much as its most expensive member. Cheap and weak.
//
// LmCutHeuristic: the landmark-cut heuristic (Helmert and Domshlak 2009). Repeatedly: compute
// h_max, take the supporter graph of the most expensive preconditions, and cut it between the
// state and the "goal zone" (the facts from which the goal is reached for free); the operators
// crossing the cut form a disjunctive action landmark, whose cheapest cost is added to h and
// taken off each of them. Stops when h_max reaches 0. The sum of the cut costs is admissible and
// dominates h_max; on unit-cost tasks it is usually within a few steps of the true distance.
// Both report a dead end exactly when the goal is relaxed-unreachable.
#include <string>
#include <vector>

#include "iropro/planner/heuristic.h"
#include "iropro/planner/max_cost_exploration.h"

namespace iropro {
namespace planner {

class HMaxHeuristic : public Heuristic {
 public:
  explicit HMaxHeuristic(const GroundTask& task);
  int evaluate(const StateWord* state) override;
  void setGoal(const std::vector<int>& goal_facts) override { exploration_.setGoal(goal_facts); }
  std::string name() const override { return "h_max"; }

 private:
  MaxCostExploration exploration_;
  std::vector<int> cost_;
};

class LmCutHeuristic : public Heuristic {
 public:
  explicit LmCutHeuristic(const GroundTask& task);
  int evaluate(const StateWord* state) override;
  void setGoal(const std::vector<int>& goal_facts) override { exploration_.setGoal(goal_facts); }
  std::string name() const override { return "LM-cut"; }

  /// Landmarks (cuts) found by the last evaluate().
  int cutsFound() const { return cuts_; }

 private:
  void markGoalZone();
  /// Operators crossing from the state's side of the supporter graph into the goal zone.
  void findCut(const StateWord* state);

  MaxCostExploration exploration_;
  std::vector<int> base_cost_, cost_;
  std::vector<char> in_goal_zone_, seen_;
  std::vector<char> in_cut_;
  std::vector<int> stack_, cut_;
  int cuts_ = 0;
};

}  // namespace planner
}  // namespace iropro

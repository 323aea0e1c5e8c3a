#pragma once
// Fact landmarks of a task and the orderings between them: facts that every plan makes true at
// some point. Found by back-chaining from the goal (Richter, Helmert and Westphal's method for
// fact landmarks): for a landmark f not true initially, the "first achievers" are the operators
// adding f that can apply before f is first reached (relaxed exploration from the initial state
// with every achiever of f left out); a precondition shared by all of them is a landmark too,
// ordered greedy-necessarily before f (it holds right before f first becomes true).
#include <vector>

#include "iropro/planner/ground_task.h"
#include "iropro/planner/search_limits.h"

namespace iropro {
namespace planner {

class LandmarkGraph {
 public:
  /// `limits` (optional) is checked during the exploration; LimitExceeded propagates.
  explicit LandmarkGraph(const GroundTask& task, SearchLimits* limits = nullptr);

  int size() const { return int(fact_.size()); }
  int fact(int lm) const { return fact_[size_t(lm)]; }
  bool isGoal(int lm) const { return is_goal_[size_t(lm)] != 0; }
  /// Landmarks that must hold right before `lm` first becomes true.
  const std::vector<int>& parents(int lm) const { return parents_[size_t(lm)]; }
  const std::vector<int>& children(int lm) const { return children_[size_t(lm)]; }
  /// Landmark of a fact, -1 if it is none.
  int landmarkOf(int fact) const { return landmark_of_[size_t(fact)]; }
  int orderings() const { return orderings_; }
  /// Landmarks added by an operator (precomputed).
  const std::vector<int>& addedBy(int op) const { return added_by_[size_t(op)]; }

 private:
  int add(int fact, bool goal);
  bool isAncestor(int a, int b) const;
  /// Facts reachable from the initial state when the achievers of `fact` are left out.
  void reachableWithout(int fact, std::vector<char>& reached);

  const GroundTask& task_;
  SearchLimits* limits_;
  std::vector<int> fact_;
  std::vector<char> is_goal_;
  std::vector<std::vector<int>> parents_, children_;
  std::vector<int> landmark_of_;
  std::vector<std::vector<int>> added_by_;
  int orderings_ = 0;
  IdLists achievers_, pre_of_;
  std::vector<int> counter_, queue_;
};

}  // namespace planner
}  // namespace iropro

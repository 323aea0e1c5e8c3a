#pragma once
// A goal agenda: the goal facts split into groups to be achieved one after the other, when some
// goals must come before others (a tower is built from the bottom: once b1 sits on b2, b2 cannot
// be put anywhere without taking b1 off again).
//
// Goal B must come before goal A when B cannot be achieved while A holds: every operator that
// adds B either deletes A or needs a fact that can never be true together with A. "Never
// together" comes from h^2 pair reachability (PairReachability). On tasks too large for that table
// a cheaper test stands in: B is relaxed-unreachable, by operators that keep A, from an estimate of
// the state A leaves (the initial facts, plus A and what every achiever of A adds, minus what
// every achiever of A deletes); it finds fewer orderings. Groups are the layers of the resulting
// order; goals on a cycle end up together.
#include <vector>

#include "iropro/planner/ground_task.h"
#include "iropro/planner/search_limits.h"

namespace iropro {
namespace planner {

class GoalAgenda {
 public:
  /// `max_pair_work`: the largest h^2 table to build (word operations, see
  /// PairReachability::estimatedWork); `max_estimate_work`: the largest fallback computation.
  explicit GoalAgenda(const GroundTask& task, SearchLimits* limits = nullptr, double max_pair_work = 5e7,
                      double max_estimate_work = 2e7);

  /// Groups of goal facts in the order to achieve them; together they are the task's goal.
  const std::vector<std::vector<int>>& groups() const { return groups_; }
  /// Number of "B before A" pairs found.
  int orderings() const { return orderings_; }
  /// Whether the orderings came from h^2 mutexes (else from the cheaper estimate, or none).
  bool usedMutexes() const { return used_mutexes_; }

 private:
  void orderByMutexes(const GroundTask& task, SearchLimits* limits);
  void orderByEstimate(const GroundTask& task, SearchLimits* limits);
  void layer(const std::vector<int>& goals);

  std::vector<std::vector<int>> before_;  // per goal index: goals that must precede it
  std::vector<std::vector<int>> groups_;
  int orderings_ = 0;
  bool used_mutexes_ = false;
};

}  // namespace planner
}  // namespace iropro

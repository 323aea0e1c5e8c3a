#pragma once
// What a search asks of a state evaluator: an estimate of the distance to the goal, or "dead end"
// when the goal cannot be reached from the state at all, plus (optionally) the operators it
// considers helpful there. Searches hold a Heuristic&, so evaluators are swappable.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "iropro/planner/state_registry.h"

namespace iropro {
namespace planner {

class Heuristic {
 public:
  static constexpr int kDeadEnd = std::numeric_limits<int>::max();

  virtual ~Heuristic() = default;
  /// The estimate for `state`, or kDeadEnd.
  virtual int evaluate(const StateWord* state) = 0;
  /// Helpful operators of the state evaluated last (empty if the heuristic has no notion of them).
  virtual const std::vector<int>& helpfulOperators() const { return none_; }
  /// Estimates the distance to these goal facts from now on (a stage of a goal agenda); the
  /// task's own goal until called.
  virtual void setGoal(const std::vector<int>& goal_facts) = 0;
  virtual std::string name() const = 0;
  /// Elementary steps done so far (facts and operators visited): a measure of effort that, unlike
  /// the clock, gives the same count on every run, so that searches can share time reproducibly.
  virtual uint64_t work() const { return 0; }

  /// Path-dependent heuristics (the landmark count) keep data per search state: a search tells
  /// them, before evaluating a state, how it was reached. State ids are the search's own (dense,
  /// from 0 for the initial state). Path-independent heuristics ignore both calls.
  virtual void reachedInitialState(uint32_t /*id*/, const StateWord* /*state*/) {}
  virtual void reachedState(uint32_t /*parent*/, int /*op*/, uint32_t /*id*/, const StateWord* /*state*/) {}

 private:
  std::vector<int> none_;
};

/// The number of goal facts not yet true: cheap, uninformed, no helpful operators. A baseline that
/// shows the searches are independent of h_FF.
class GoalCountHeuristic : public Heuristic {
 public:
  explicit GoalCountHeuristic(const GroundTask& task) : goal_(task.goalFacts()) {}
  int evaluate(const StateWord* state) override {
    int n = 0;
    for (int f : goal_) n += testFact(state, f) ? 0 : 1;
    return n;
  }
  void setGoal(const std::vector<int>& goal_facts) override { goal_ = goal_facts; }
  std::string name() const override { return "goal count"; }

 private:
  std::vector<int> goal_;
};

}  // namespace planner
}  // namespace iropro

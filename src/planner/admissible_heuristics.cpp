#include "iropro/planner/admissible_heuristics.h"

#include <algorithm>
#include <stdexcept>

namespace iropro {
namespace planner {

namespace {
/// Unit cost for every operator of the task, 0 for the artificial goal operator.
std::vector<int> unitCosts(const MaxCostExploration& e) {
  std::vector<int> c(size_t(e.numOperators()), 1);
  c[size_t(e.goalOp())] = 0;
  return c;
}
}  // namespace

HMaxHeuristic::HMaxHeuristic(const GroundTask& task) : exploration_(task), cost_(unitCosts(exploration_)) {}

int HMaxHeuristic::evaluate(const StateWord* state) {
  exploration_.explore(state, cost_, true);
  const int h = exploration_.factCost(exploration_.goalFact());
  return h == MaxCostExploration::kUnreached ? kDeadEnd : h;
}

LmCutHeuristic::LmCutHeuristic(const GroundTask& task) : exploration_(task), base_cost_(unitCosts(exploration_)) {
  in_goal_zone_.assign(size_t(exploration_.numFacts()), 0);
  seen_.assign(size_t(exploration_.numFacts()), 0);
  in_cut_.assign(size_t(exploration_.numOperators()), 0);
}

void LmCutHeuristic::markGoalZone() {
  std::fill(in_goal_zone_.begin(), in_goal_zone_.end(), 0);
  stack_.clear();
  const int goal = exploration_.goalFact();
  in_goal_zone_[size_t(goal)] = 1;
  stack_.push_back(goal);
  while (!stack_.empty()) {
    const int f = stack_.back();
    stack_.pop_back();
    for (int o : exploration_.achievers(f)) {
      if (cost_[size_t(o)] != 0 || !exploration_.opReached(o)) continue;
      const int s = exploration_.supporter(o);
      if (in_goal_zone_[size_t(s)]) continue;
      in_goal_zone_[size_t(s)] = 1;
      stack_.push_back(s);
    }
  }
}

void LmCutHeuristic::findCut(const StateWord* state) {
  std::fill(seen_.begin(), seen_.end(), 0);
  for (int o : cut_) in_cut_[size_t(o)] = 0;
  cut_.clear();
  stack_.clear();
  auto visit = [&](int f) {
    if (seen_[size_t(f)]) return;
    seen_[size_t(f)] = 1;
    stack_.push_back(f);
  };
  const int nf = exploration_.numFacts() - 2;
  for (int f = 0; f < nf; ++f)
    if (testFact(state, f)) visit(f);
  visit(exploration_.trueFact());
  while (!stack_.empty()) {
    const int f = stack_.back();
    stack_.pop_back();
    for (int o : exploration_.preconditionOf(f)) {
      if (exploration_.supporter(o) != f || !exploration_.opReached(o)) continue;
      for (int a : exploration_.adds(o)) {
        if (!in_goal_zone_[size_t(a)]) {
          visit(a);
        } else if (!in_cut_[size_t(o)]) {
          in_cut_[size_t(o)] = 1;
          cut_.push_back(o);
        }
      }
    }
  }
}

int LmCutHeuristic::evaluate(const StateWord* state) {
  cost_ = base_cost_;
  cuts_ = 0;
  exploration_.explore(state, cost_, false);
  const int goal = exploration_.goalFact();
  if (exploration_.factCost(goal) == MaxCostExploration::kUnreached) return kDeadEnd;
  int h = 0;
  while (exploration_.factCost(goal) != 0) {
    markGoalZone();
    findCut(state);
    int m = MaxCostExploration::kUnreached;
    for (int o : cut_) m = std::min(m, cost_[size_t(o)]);
    // A positive h_max always has a non-empty cut of positive-cost operators; anything else is a
    // bug here, and an estimate from a broken cut could make the "optimal" plan longer than needed.
    if (cut_.empty() || m <= 0) throw std::logic_error("LM-cut: empty or zero-cost cut");
    h += m;
    ++cuts_;
    for (int o : cut_) cost_[size_t(o)] -= m;
    exploration_.explore(state, cost_, false);
  }
  return h;
}

}  // namespace planner
}  // namespace iropro

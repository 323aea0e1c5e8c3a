#include "iropro/planner/max_cost_exploration.h"

#include <algorithm>

namespace iropro {
namespace planner {

MaxCostExploration::MaxCostExploration(const GroundTask& task)
    : task_(task), num_facts_(task.numFacts() + 2), num_ops_(task.numOperators() + 1) {
  add_.reserve(size_t(num_ops_), task.add.data.size() + 1);
  for (int o = 0; o < task.numOperators(); ++o) add_.add(task.adds(o).begin(), task.adds(o).end());
  const int goal = goalFact();
  add_.add(&goal, &goal + 1);
  achievers_ = invertIdLists(add_, num_facts_);
  fact_cost_.assign(size_t(num_facts_), kUnreached);
  unsatisfied_.assign(size_t(num_ops_), 0);
  supporter_.assign(size_t(num_ops_), -1);
  setGoal(task.goalFacts());
}

void MaxCostExploration::setGoal(const std::vector<int>& goal_facts) {
  pre_ = IdLists();
  pre_.reserve(size_t(num_ops_), task_.pre.data.size() + goal_facts.size() + size_t(num_ops_));
  const int t = trueFact();
  // Each precondition once: the exploration counts them down.
  auto add_unique = [&](const int* b, const int* e) {
    std::vector<int> p(b, e);
    std::sort(p.begin(), p.end());
    p.erase(std::unique(p.begin(), p.end()), p.end());
    if (p.empty()) p.push_back(t);
    pre_.add(p);
  };
  for (int o = 0; o < task_.numOperators(); ++o)
    add_unique(task_.preconditions(o).begin(), task_.preconditions(o).end());
  add_unique(goal_facts.data(), goal_facts.data() + goal_facts.size());
  pre_of_ = invertIdLists(pre_, num_facts_);
}

void MaxCostExploration::push(int fact, int cost) {
  if (cost >= fact_cost_[size_t(fact)]) return;
  fact_cost_[size_t(fact)] = cost;
  if (size_t(cost) >= buckets_.size()) buckets_.resize(size_t(cost) + 1);
  buckets_[size_t(cost)].push_back(fact);
}

void MaxCostExploration::explore(const StateWord* state, const std::vector<int>& op_cost, bool stop_at_goal) {
  std::fill(fact_cost_.begin(), fact_cost_.end(), kUnreached);
  for (int o = 0; o < num_ops_; ++o) {
    unsatisfied_[size_t(o)] = pre_[o].size();
    supporter_[size_t(o)] = -1;
  }
  for (auto& b : buckets_) b.clear();
  const int nf = task_.numFacts();
  for (int f = 0; f < nf; ++f)
    if (testFact(state, f)) push(f, 0);
  push(trueFact(), 0);
  const int goal = goalFact();
  for (size_t c = 0; c < buckets_.size(); ++c) {
    // Facts pushed into this bucket while it is processed (zero-cost operators) are appended to
    // it, so index through it rather than iterating.
    for (size_t i = 0; i < buckets_[c].size(); ++i) {
      const int f = buckets_[c][i];
      if (fact_cost_[size_t(f)] != int(c)) continue;  // settled cheaper already
      if (f == goal && stop_at_goal) return;
      for (int o : pre_of_[f]) {
        if (--unsatisfied_[size_t(o)] != 0) continue;
        supporter_[size_t(o)] = f;  // facts settle in cost order: f is a most expensive precondition
        const int cost = int(c) + op_cost[size_t(o)];
        for (int a : add_[o]) push(a, cost);
      }
    }
  }
}

}  // namespace planner
}  // namespace iropro

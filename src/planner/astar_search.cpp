#include "iropro/planner/astar_search.h"

#include <algorithm>

namespace iropro {
namespace planner {

AStarSearch::AStarSearch(const GroundTask& task, Heuristic& heuristic, SearchLimits& limits)
    : SearchEngine(task, heuristic, limits), registry_(task.numFacts()), successors_(task) {}

std::string AStarSearch::name() const {
  return (weight_ == 1 ? std::string("A*") : "weighted A* (w = " + std::to_string(weight_) + ")") + " with " +
         heuristic_.name();
}

void AStarSearch::extractPlan(uint32_t goal_id) {
  plan_.clear();
  for (uint32_t n = goal_id; n != 0; n = parent_[n]) plan_.push_back(via_[n]);
  std::reverse(plan_.begin(), plan_.end());
}

SearchStatus AStarSearch::search() {
  plan_.clear();
  std::vector<StateWord> init = initialState(task_);
  scratch_.assign(init.size(), 0);
  registry_.insert(init.data());
  const int h0 = evaluate(init.data());
  stats_.initial_h = h0;
  report(name() + ", h(init) = " + (h0 == Heuristic::kDeadEnd ? std::string("dead end") : std::to_string(h0)));
  parent_.assign(1, 0);
  via_.assign(1, -1);
  g_.assign(1, 0);
  h_.assign(1, h0);
  closed_.assign(1, 0);
  if (h0 == Heuristic::kDeadEnd || pruned(0, h0)) return SearchStatus::kExhausted;
  open_.push(OpenEntry{weight_ * h0, h0, seq_++, 0, 0});
  while (!open_.empty()) {
    const OpenEntry e = open_.top();
    open_.pop();
    if (e.g != g_[e.id]) continue;  // a shorter path to this state was found after this entry
    limits_.checkTime();            // an LM-cut evaluation can take milliseconds on big tasks
    if (e.f > lower_bound_) {
      lower_bound_ = e.f;
      report("  f = " + std::to_string(e.f) + " after " + std::to_string(stats_.expanded) + " expansions, " +
             std::to_string(registry_.size()) + " states");
    }
    if (satisfiesGoal(task_, registry_.get(e.id))) {
      extractPlan(e.id);
      lower_bound_ = int(plan_.size());
      return SearchStatus::kSolved;
    }
    if (closed_[e.id]) ++reopened_;
    closed_[e.id] = 1;
    ++stats_.expanded;
    successors_.applicableOperators(registry_.get(e.id), applicable_);
    const int g = e.g + 1;
    for (int op : applicable_) {
      applyOperator(task_, op, registry_.get(e.id), scratch_.data(), registry_.words());
      ++stats_.generated;
      auto [id, fresh] = registry_.insert(scratch_.data());
      if (fresh) {
        parent_.push_back(e.id);
        via_.push_back(op);
        g_.push_back(g);
        closed_.push_back(0);
        const int h = evaluate(scratch_.data());
        h_.push_back(h);
        if (h == Heuristic::kDeadEnd || pruned(g, h)) continue;
        open_.push(OpenEntry{g + weight_ * h, h, seq_++, id, g});
      } else if (g < g_[id] && h_[id] != Heuristic::kDeadEnd && !pruned(g, h_[id])) {
        parent_[id] = e.id;
        via_[id] = op;
        g_[id] = g;
        open_.push(OpenEntry{g + weight_ * h_[id], h_[id], seq_++, id, g});
      }
    }
  }
  report(name() + ": all " + std::to_string(registry_.size()) + " reachable states" +
         (bound_ == std::numeric_limits<int>::max() ? "" : " within the bound") + " visited");
  return SearchStatus::kExhausted;
}

}  // namespace planner
}  // namespace iropro

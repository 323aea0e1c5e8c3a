#include "iropro/planner/greedy_best_first_search.h"

#include <algorithm>

namespace iropro {
namespace planner {

GreedyBestFirstSearch::GreedyBestFirstSearch(const GroundTask& task, Heuristic& heuristic, SearchLimits& limits)
    : SearchEngine(task, heuristic, limits), registry_(task.numFacts()), successors_(task) {
  helpful_mark_.assign(size_t(task.numOperators()), 0);
}

void GreedyBestFirstSearch::expand(uint32_t id, int h, int& best_h) {
  ++stats_.expanded;
  if (h < best_h) {
    best_h = h;
    priority_helpful_ -= boost_;
    report("  h = " + std::to_string(h) + " after " + std::to_string(stats_.expanded) + " expansions, " +
           std::to_string(registry_.size()) + " states");
  }
  if (use_helpful_) {
    if (++mark_ == 0) {
      std::fill(helpful_mark_.begin(), helpful_mark_.end(), 0u);
      mark_ = 1;
    }
    for (int o : heuristic_.helpfulOperators()) helpful_mark_[o] = mark_;
  }
  successors_.applicableOperators(registry_.get(id), applicable_);
  // Helpful successors first: within one h bucket the queue is FIFO.
  if (use_helpful_)
    for (int o : applicable_)
      if (helpful_mark_[o] == mark_) {
        open_helpful_.push(h, Entry{id, o});
        open_all_.push(h, Entry{id, o});
      }
  for (int o : applicable_)
    if (!use_helpful_ || helpful_mark_[o] != mark_) open_all_.push(h, Entry{id, o});
}

void GreedyBestFirstSearch::extractPlan(uint32_t goal_id) {
  plan_.clear();
  for (uint32_t n = goal_id; n != 0; n = parent_[n]) plan_.push_back(via_[n]);
  std::reverse(plan_.begin(), plan_.end());
}

SearchStatus GreedyBestFirstSearch::search() {
  plan_.clear();
  std::vector<StateWord> init = initialState(task_);
  scratch_.assign(init.size(), 0);
  registry_.insert(init.data());
  heuristic_.reachedInitialState(0, init.data());
  parent_.assign(1, 0);
  via_.assign(1, -1);
  if (satisfiesGoal(task_, init.data())) return SearchStatus::kSolved;
  int h = evaluate(init.data());
  stats_.initial_h = h;
  report("greedy best-first search (deferred evaluation, helpful operators preferred), h(init) = " +
         (h == Heuristic::kDeadEnd ? std::string("dead end") : std::to_string(h)));
  if (h == Heuristic::kDeadEnd) return SearchStatus::kExhausted;
  int best_h = h + 1;
  expand(0, h, best_h);
  while (!open_all_.empty() || !open_helpful_.empty()) {
    // Alternate: take from the list with the fewer turns (the helpful one gets boosts).
    BucketQueue<Entry>* q;
    if (open_helpful_.empty()) q = &open_all_;
    else if (open_all_.empty()) q = &open_helpful_;
    else q = priority_helpful_ <= priority_all_ ? &open_helpful_ : &open_all_;
    (q == &open_helpful_ ? priority_helpful_ : priority_all_) += 1;
    const Entry e = q->pop();
    applyOperator(task_, e.op, registry_.get(e.parent), scratch_.data(), registry_.words());
    ++stats_.generated;
    auto [id, fresh] = registry_.insert(scratch_.data());
    if (!fresh) continue;
    parent_.push_back(e.parent);
    via_.push_back(e.op);
    heuristic_.reachedState(e.parent, e.op, id, scratch_.data());
    if (satisfiesGoal(task_, scratch_.data())) {
      extractPlan(id);
      return SearchStatus::kSolved;
    }
    const int hs = evaluate(scratch_.data());
    if (hs == Heuristic::kDeadEnd) continue;
    expand(id, hs, best_h);
  }
  report("greedy best-first search: all " + std::to_string(registry_.size()) + " reachable states visited");
  return SearchStatus::kExhausted;
}

}  // namespace planner
}  // namespace iropro

#include "iropro/planner/lazy_multi_queue_search.h"

#include <algorithm>

namespace iropro {
namespace planner {

LazyMultiQueueSearch::LazyMultiQueueSearch(const GroundTask& task, std::vector<Heuristic*> heuristics,
                                           SearchLimits& limits)
    : SteppableSearch(task, *heuristics.at(0), limits),
      heuristics_(std::move(heuristics)),
      registry_(task.numFacts()),
      successors_(task) {
  preferred_mark_.assign(size_t(task.numOperators()), 0);
}

std::string LazyMultiQueueSearch::name() const {
  std::string n = "lazy greedy search on ";
  for (size_t i = 0; i < heuristics_.size(); ++i) n += (i ? " + " : "") + heuristics_[i]->name();
  return n;
}

uint64_t LazyMultiQueueSearch::work() const {
  uint64_t w = stats_.generated;
  for (const Heuristic* h : heuristics_) w += h->work();
  return w;
}

void LazyMultiQueueSearch::extractPlan(uint32_t goal_id) {
  plan_.clear();
  for (uint32_t n = goal_id; n != 0; n = parent_[n]) plan_.push_back(via_[n]);
  std::reverse(plan_.begin(), plan_.end());
}

void LazyMultiQueueSearch::expand(uint32_t id, const std::vector<int>& h) {
  ++stats_.expanded;
  bool progress = false;
  for (size_t i = 0; i < h.size(); ++i)
    if (h[i] < best_h_[i]) {
      best_h_[i] = h[i];
      progress = true;
    }
  if (progress) {
    for (Queue& q : queues_)
      if (q.preferred) q.priority -= boost_;
    std::string line = "  h =";
    for (size_t i = 0; i < h.size(); ++i) line += (i ? " / " : " ") + std::to_string(best_h_[i]);
    report(line + " after " + std::to_string(stats_.expanded) + " expansions, " + std::to_string(registry_.size()) +
           " states");
  }
  if (use_preferred_) {
    if (++mark_ == 0) {
      std::fill(preferred_mark_.begin(), preferred_mark_.end(), 0u);
      mark_ = 1;
    }
    for (Heuristic* he : heuristics_)
      for (int o : he->helpfulOperators()) preferred_mark_[size_t(o)] = mark_;
  }
  successors_.applicableOperators(registry_.get(id), applicable_);
  // Preferred successors first: within one bucket the lists are FIFO.
  for (int pass = use_preferred_ ? 0 : 1; pass < 2; ++pass)
    for (int o : applicable_) {
      const bool pref = use_preferred_ && preferred_mark_[size_t(o)] == mark_;
      if (pref != (pass == 0)) continue;
      for (Queue& q : queues_)
        if (!q.preferred || pref) q.open.push(h[size_t(q.heuristic)], Entry{id, o});
    }
}

void LazyMultiQueueSearch::begin() {
  done_ = false;
  plan_.clear();
  std::vector<StateWord> init = initialState(task_);
  scratch_.assign(init.size(), 0);
  registry_.insert(init.data());
  parent_.assign(1, 0);
  via_.assign(1, -1);
  queues_.clear();
  for (size_t i = 0; i < heuristics_.size(); ++i) {
    queues_.emplace_back();
    queues_.back().heuristic = int(i);
    if (use_preferred_) {
      queues_.emplace_back();
      queues_.back().heuristic = int(i);
      queues_.back().preferred = true;
    }
  }
  if (satisfiesGoal(task_, init.data())) {
    finish(SearchStatus::kSolved);
    return;
  }
  h_.assign(heuristics_.size(), 0);
  for (Heuristic* he : heuristics_) he->reachedInitialState(0, init.data());
  const bool alive = evaluateAll(init.data());
  stats_.initial_h = h_[0];
  std::string line = name() + ", h(init) =";
  for (size_t i = 0; i < h_.size(); ++i)
    line += (i ? " / " : " ") + (h_[i] == Heuristic::kDeadEnd ? std::string("dead end") : std::to_string(h_[i]));
  report(line);
  if (!alive) {
    finish(SearchStatus::kExhausted);
    return;
  }
  best_h_.assign(h_.size(), Heuristic::kDeadEnd);
  expand(0, h_);
}

bool LazyMultiQueueSearch::evaluateAll(const StateWord* s) {
  for (size_t i = 0; i < heuristics_.size(); ++i) {
    h_[i] = i == 0 ? evaluate(s) : heuristics_[i]->evaluate(s);
    if (h_[i] == Heuristic::kDeadEnd) return false;
  }
  return true;
}

bool LazyMultiQueueSearch::step(uint64_t expansions) {
  if (done_) return true;
  for (uint64_t n = 0; n < expansions; ++n) {
    Queue* q = nullptr;
    for (Queue& c : queues_)
      if (!c.open.empty() && (!q || c.priority < q->priority)) q = &c;
    if (!q) {
      report(name() + ": all " + std::to_string(registry_.size()) + " reachable states visited");
      return finish(SearchStatus::kExhausted);
    }
    ++q->priority;
    const Entry e = q->open.pop();
    applyOperator(task_, e.op, registry_.get(e.parent), scratch_.data(), registry_.words());
    ++stats_.generated;
    auto [id, fresh] = registry_.insert(scratch_.data());
    if (!fresh) continue;
    parent_.push_back(e.parent);
    via_.push_back(e.op);
    for (Heuristic* he : heuristics_) he->reachedState(e.parent, e.op, id, scratch_.data());
    if (satisfiesGoal(task_, scratch_.data())) {
      extractPlan(id);
      return finish(SearchStatus::kSolved);
    }
    if (!evaluateAll(scratch_.data())) continue;
    expand(id, h_);
  }
  return false;
}

}  // namespace planner
}  // namespace iropro

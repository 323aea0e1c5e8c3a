#include "iropro/planner/best_first_width_search.h"

#include <algorithm>

namespace iropro {
namespace planner {

BestFirstWidthSearch::BestFirstWidthSearch(const GroundTask& task, FFHeuristic& heuristic, SearchLimits& limits)
    : SteppableSearch(task, heuristic, limits),
      ff_(heuristic),
      registry_(task.numFacts()),
      successors_(task),
      novelty_(task.numFacts()) {
  is_goal_.assign(size_t(task.numFacts()), 0);
  for (int g : task.goalFacts()) is_goal_[size_t(g)] = 1;
}

int BestFirstWidthSearch::openGoals(uint32_t parent, int op, const StateWord* s) {
  if (measure_) {
    // The state's id, if it is kept, is the next one (ids are dense).
    const uint32_t id = uint32_t(nodes_.size());
    if (op < 0) measure_->reachedInitialState(id, s);
    else measure_->reachedState(parent, op, id, s);
    return measure_->evaluate(s);
  }
  int n = 0;
  for (int g : task_.goalFacts()) n += testFact(s, g) ? 0 : 1;
  return n;
}

void BestFirstWidthSearch::trueFacts(const StateWord* s, std::vector<int>& out) const {
  out.clear();
  for (int w = 0; w < registry_.words(); ++w)
    for (StateWord bits = s[w]; bits; bits &= bits - 1) out.push_back(w * 64 + __builtin_ctzll(bits));
}

void BestFirstWidthSearch::addState(uint32_t parent, int op, const StateWord* s) {
  ++stats_.evaluated;
  Node n{parent, op, openGoals(parent, op, s), 0, 0, bits_.size()};
  const Node* p = op < 0 ? nullptr : &nodes_[parent];
  if (n.open_goals == Heuristic::kDeadEnd) {
    ++stats_.dead_ends;
    registry_.insert(s);  // never again
    nodes_.push_back(n);
    return;
  }
  const bool new_anchor = !p || n.open_goals < p->open_goals;
  if (new_anchor) {
    // The facts h_FF's relaxed plan from here adds are what #r counts from now on.
    limits_.check();
    if (ff_.evaluate(s) == Heuristic::kDeadEnd) {
      ++stats_.dead_ends;
      registry_.insert(s);  // never again
      nodes_.push_back(n);
      return;
    }
    anchor_.clear();
    for (int o : ff_.relaxedPlan())
      for (int f : task_.adds(o)) anchor_.push_back(f);
    std::sort(anchor_.begin(), anchor_.end());
    anchor_.erase(std::unique(anchor_.begin(), anchor_.end()), anchor_.end());
    n.anchor = uint32_t(anchor_facts_.size());
    bits_.resize(bits_.size() + (anchor_.size() + 63) / 64, 0);
  } else {
    // Same anchor: the parent's achieved facts plus those `op` adds now.
    n.anchor = p->anchor;
    n.achieved = p->achieved;
    const std::vector<int>& r = anchor_facts_[p->anchor];
    const size_t words = (r.size() + 63) / 64;
    bits_.resize(bits_.size() + words, 0);  // may move: copy by offset
    std::copy(bits_.begin() + long(p->bits), bits_.begin() + long(p->bits + words), bits_.begin() + long(n.bits));
    for (int f : task_.adds(op)) {
      auto it = std::lower_bound(r.begin(), r.end(), f);
      if (it == r.end() || *it != f) continue;
      const size_t k = size_t(it - r.begin());
      uint64_t& w = bits_[n.bits + k / 64];
      if (w & (uint64_t(1) << (k % 64))) continue;
      w |= uint64_t(1) << (k % 64);
      ++n.achieved;
    }
  }
  const uint64_t partition = (uint64_t(uint32_t(n.open_goals)) << 32) | uint32_t(n.achieved);
  trueFacts(s, facts_);
  const std::vector<int>* changed = nullptr;
  if (p && p->open_goals == n.open_goals && p->achieved == n.achieved) {
    // Same partition as the parent: only tuples with a fact `op` made true can be new.
    const StateWord* ps = registry_.get(parent);
    added_.clear();
    for (int f : task_.adds(op))
      if (!testFact(ps, f)) added_.push_back(f);
    changed = &added_;
  }
  // Look first, record later: a state that is dropped or dead must not make others look old.
  const int width = novelty_.evaluate(partition, facts_, changed, false);
  if (prune_above_ > 0 && width > prune_above_ && p) {
    bits_.resize(n.bits);  // nothing of it is kept
    ++pruned_;
    return;
  }
  if (check_dead_ends_ && !new_anchor) {
    limits_.check();
    if (ff_.evaluate(s) == Heuristic::kDeadEnd) {
      ++stats_.dead_ends;
      bits_.resize(n.bits);
      registry_.insert(s);  // never again
      nodes_.push_back(n);
      return;
    }
  }
  novelty_.evaluate(partition, facts_, changed, true);
  if (new_anchor) anchor_facts_.push_back(anchor_);
  const uint32_t id = registry_.insert(s).first;
  (void)id;  // == nodes_.size(): ids are dense
  nodes_.push_back(n);
  if (stride_ == 0) stride_ = std::max(int(task_.goalFacts().size()), 4 * n.open_goals) + 1;  // the initial state
  open_.push((width - 1) * stride_ + std::min(n.open_goals, stride_ - 1), uint32_t(nodes_.size() - 1));
}

void BestFirstWidthSearch::begin() {
  done_ = false;
  stride_ = 0;
  plan_.clear();
  std::vector<StateWord> init = initialState(task_);
  scratch_.assign(init.size(), 0);
  ff_.setComputeHelpful(false);
  if (satisfiesGoal(task_, init.data())) {
    finish(SearchStatus::kSolved);
    return;
  }
  addState(0, -1, init.data());
  if (open_.empty()) {
    stats_.initial_h = Heuristic::kDeadEnd;
    report(name() + ": the initial state is a dead end");
    finish(SearchStatus::kExhausted);
    return;
  }
  stats_.initial_h = nodes_[0].open_goals;
  best_goals_ = nodes_[0].open_goals;
  report(name() + " (novelty w(#g, #r), then #g" +
         (prune_above_ > 0 ? ", states of novelty above " + std::to_string(prune_above_) + " dropped" : std::string()) +
         "), open goals in the initial state: " + std::to_string(best_goals_));
}

void BestFirstWidthSearch::extractPlan(uint32_t goal_id) {
  plan_.clear();
  for (uint32_t n = goal_id; n != 0; n = nodes_[n].parent) plan_.push_back(nodes_[n].op);
  std::reverse(plan_.begin(), plan_.end());
}

bool BestFirstWidthSearch::step(uint64_t expansions) {
  if (done_) return true;
  for (uint64_t k = 0; k < expansions; ++k) {
    if (open_.empty()) {
      if (pruned_ > 0) {
        report(name() + ": no novel state left (" + std::to_string(pruned_) + " dropped for their novelty)");
        return finish(SearchStatus::kFailed);
      }
      report(name() + ": all " + std::to_string(registry_.size()) + " reachable states visited");
      return finish(SearchStatus::kExhausted);
    }
    const uint32_t id = open_.pop();
    limits_.check();
    ++stats_.expanded;
    if (nodes_[id].open_goals < best_goals_) {
      best_goals_ = nodes_[id].open_goals;
      report("  " + std::to_string(best_goals_) + " goals open after " + std::to_string(stats_.expanded) +
             " expansions, " + std::to_string(registry_.size()) + " states, " + std::to_string(novelty_.partitions()) +
             " novelty partitions");
    }
    successors_.applicableOperators(registry_.get(id), applicable_);
    for (int o : applicable_) {
      applyOperator(task_, o, registry_.get(id), scratch_.data(), registry_.words());
      ++stats_.generated;
      if (registry_.contains(scratch_.data())) continue;
      if (satisfiesGoal(task_, scratch_.data())) {
        registry_.insert(scratch_.data());
        nodes_.push_back(Node{id, o, 0, 0, 0, 0});
        extractPlan(uint32_t(nodes_.size() - 1));
        return finish(SearchStatus::kSolved);
      }
      addState(id, o, scratch_.data());
    }
  }
  return false;
}

}  // namespace planner
}  // namespace iropro

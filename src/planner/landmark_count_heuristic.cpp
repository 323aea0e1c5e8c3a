#include "iropro/planner/landmark_count_heuristic.h"

#include <algorithm>

namespace iropro {
namespace planner {

LandmarkCountHeuristic::LandmarkCountHeuristic(const GroundTask& task, std::shared_ptr<const LandmarkGraph> graph)
    : task_(task), graph_(std::move(graph)), successors_(task), words_(std::max(1, (graph_->size() + 63) / 64)) {
  scratch_.assign(size_t(words_), 0);
  setGoal(task.goalFacts());
}

void LandmarkCountHeuristic::setGoal(const std::vector<int>& goal_facts) {
  goal_lm_.assign(size_t(graph_->size()), 0);
  for (int f : goal_facts) {
    const int lm = graph_->landmarkOf(f);
    if (lm >= 0) goal_lm_[size_t(lm)] = 1;
  }
}

void LandmarkCountHeuristic::ensure(uint32_t id) {
  const size_t need = (size_t(id) + 1) * size_t(words_);
  if (accepted_.size() < need) accepted_.resize(std::max(need, accepted_.size() * 3 / 2), 0);
}

void LandmarkCountHeuristic::reachedInitialState(uint32_t id, const StateWord* state) {
  ensure(id);
  uint64_t* a = accepted(id);
  std::fill(a, a + words_, 0);
  for (int lm = 0; lm < graph_->size(); ++lm)
    if (testFact(state, graph_->fact(lm))) accept(a, lm);
  current_ = id;
}

void LandmarkCountHeuristic::reachedState(uint32_t parent, int op, uint32_t id, const StateWord* state) {
  ensure(std::max(parent, id));
  const uint64_t* p = accepted(parent);
  uint64_t* a = accepted(id);
  std::copy(p, p + words_, a);
  // Only what `op` added can have become true; it is accepted when its parents were before.
  for (int lm : graph_->addedBy(op)) {
    if (isAccepted(a, lm) || !testFact(state, graph_->fact(lm))) continue;
    bool ready = true;
    for (int q : graph_->parents(lm)) ready = ready && isAccepted(p, q);
    if (ready) accept(a, lm);
  }
  current_ = id;
}

int LandmarkCountHeuristic::evaluate(const StateWord* state) {
  work_ += uint64_t(graph_->size()) + 1;
  const uint64_t* a;
  if (current_ == UINT32_MAX) {
    std::fill(scratch_.begin(), scratch_.end(), 0);
    for (int lm = 0; lm < graph_->size(); ++lm)
      if (testFact(state, graph_->fact(lm))) accept(scratch_.data(), lm);
    a = scratch_.data();
  } else {
    a = accepted(current_);
  }
  current_ = UINT32_MAX;  // the next evaluation needs its own reachedState
  int h = 0;
  std::vector<char>& wanted = wanted_;
  wanted.assign(size_t(graph_->size()), 0);
  bool any_wanted = false;
  for (int lm = 0; lm < graph_->size(); ++lm) {
    const bool true_now = testFact(state, graph_->fact(lm));
    if (!isAccepted(a, lm)) {
      ++h;
      bool ready = true;
      for (int q : graph_->parents(lm)) ready = ready && isAccepted(a, q);
      if (ready && !true_now) wanted[size_t(lm)] = 1, any_wanted = true;
      continue;
    }
    if (true_now) continue;
    bool again = goal_lm_[size_t(lm)] != 0;
    for (int c : graph_->children(lm)) again = again || !isAccepted(a, c);
    if (again) {
      ++h;
      wanted[size_t(lm)] = 1;
      any_wanted = true;
    }
  }
  preferred_.clear();
  if (any_wanted && compute_preferred_) {
    successors_.applicableOperators(state, applicable_);
    work_ += applicable_.size();
    for (int o : applicable_)
      for (int lm : graph_->addedBy(o))
        if (wanted[size_t(lm)]) {
          preferred_.push_back(o);
          break;
        }
  }
  return h;
}

}  // namespace planner
}  // namespace iropro

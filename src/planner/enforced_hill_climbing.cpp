#include "iropro/planner/enforced_hill_climbing.h"

#include <algorithm>

namespace iropro {
namespace planner {

EnforcedHillClimbing::EnforcedHillClimbing(const GroundTask& task, Heuristic& heuristic, SearchLimits& limits)
    : SearchEngine(task, heuristic, limits),
      registry_(task.numFacts()),
      successors_(task),
      ff_(dynamic_cast<const FFHeuristic*>(&heuristic)) {
  is_goal_.assign(size_t(task.numFacts()), 0);
  for (int g : task.goalFacts()) is_goal_[g] = 1;
  deleted_mark_.assign(size_t(task.numFacts()), 0);
}

bool EnforcedHillClimbing::deletesAddedGoal(int op) {
  if (!ff_) return false;
  bool adds_goal = false;
  for (int f : task_.adds(op)) adds_goal = adds_goal || is_goal_[f];
  if (!adds_goal) return false;
  if (++mark_ == 0) {
    std::fill(deleted_mark_.begin(), deleted_mark_.end(), 0u);
    mark_ = 1;
  }
  for (int o : ff_->relaxedPlan())
    for (int f : task_.deletes(o)) deleted_mark_[f] = mark_;
  for (int f : task_.adds(op))
    if (is_goal_[f] && deleted_mark_[f] == mark_) return true;
  return false;
}

void EnforcedHillClimbing::collectOperators(const StateWord* s, std::vector<int>& out) {
  if (use_all_) successors_.applicableOperators(s, out);
  else out.assign(heuristic_.helpfulOperators().begin(), heuristic_.helpfulOperators().end());
}

bool EnforcedHillClimbing::stageDone(const StateWord* s) const {
  for (int f : stage_goal_)
    if (!testFact(s, f)) return false;
  return true;
}

SearchStatus EnforcedHillClimbing::search() {
  plan_.clear();
  current_ = initialState(task_);
  scratch_.assign(current_.size(), 0);
  std::vector<std::vector<int>> stages = agenda_;
  if (stages.empty()) stages.push_back(task_.goalFacts());
  report("enforced hill-climbing with " + std::string(use_all_ ? "all" : "helpful") + " operators" +
         (stages.size() > 1 ? ", goal agenda of " + std::to_string(stages.size()) + " stages" : std::string()));
  stage_goal_.clear();
  SearchStatus status = SearchStatus::kSolved;
  for (size_t st = 0; st < stages.size() && status == SearchStatus::kSolved; ++st) {
    // Each stage adds its goals to those of the stages before.
    stage_goal_.insert(stage_goal_.end(), stages[st].begin(), stages[st].end());
    std::fill(is_goal_.begin(), is_goal_.end(), 0);
    for (int g : stage_goal_) is_goal_[g] = 1;
    heuristic_.setGoal(stage_goal_);
    status = climb(st + 1, stages.size());
  }
  heuristic_.setGoal(task_.goalFacts());
  return status;
}

SearchStatus EnforcedHillClimbing::climb(size_t stage, size_t stages) {
  int h = evaluate(current_.data());
  if (stats_.initial_h < 0) stats_.initial_h = h;
  const std::string where = stages > 1 ? "stage " + std::to_string(stage) + "/" + std::to_string(stages) + ": " : "";
  if (h == Heuristic::kDeadEnd) {
    report("enforced hill-climbing: " + where + "dead end at depth " + std::to_string(plan_.size()));
    return SearchStatus::kFailed;
  }
  collectOperators(current_.data(), current_ops_);
  if (stages > 1) report("  " + where + "h = " + std::to_string(h) + " at depth " + std::to_string(plan_.size()));
  while (!stageDone(current_.data())) {
    int better = 0;
    bool found = improve(h, better);
    if (!found && !use_all_ && retry_all_ && !plateau_too_large_) {
      // Every helpful path from here was tried: try once more with all applicable operators and
      // without added-goal-deletion pruning (either can hide the way out), then carry on as before.
      use_all_ = true;
      const bool agd = added_goal_deletion_;
      added_goal_deletion_ = false;
      successors_.applicableOperators(current_.data(), current_ops_);
      found = improve(h, better);
      use_all_ = false;
      added_goal_deletion_ = agd;
      if (found) {
        ++full_retries_;
        evaluate(current_.data());  // the heuristic's helpful operators are those of current_ again
        collectOperators(current_.data(), current_ops_);
        h = better;
        report("  h = " + std::to_string(h) + " at depth " + std::to_string(plan_.size()) +
               " (escaped with all operators)");
        continue;
      }
    }
    if (!found) {
      report("enforced hill-climbing: " + where +
             (plateau_too_large_ ? "plateau of more than " + std::to_string(plateau_limit_) + " states"
                                 : std::string("no better state reachable")) +
             " from h = " + std::to_string(h) + " at depth " + std::to_string(plan_.size()) + "; giving up");
      return SearchStatus::kFailed;
    }
    h = better;
    report("  h = " + std::to_string(h) + " at depth " + std::to_string(plan_.size()));
  }
  return SearchStatus::kSolved;
}

bool EnforcedHillClimbing::improve(int h_start, int& h_better) {
  registry_.clear();
  parent_.clear();
  via_.clear();
  ops_.clear();
  ops_start_.clear();
  registry_.insert(current_.data());
  parent_.push_back(0);
  via_.push_back(-1);
  ops_start_.push_back(0);
  ops_.insert(ops_.end(), current_ops_.begin(), current_ops_.end());
  ops_start_.push_back(uint32_t(ops_.size()));
  // Ids are handed out in breadth-first order, so the queue is simply 0, 1, 2, ... and the
  // operators of node i are ops_[ops_start_[i] .. ops_start_[i+1]).
  const uint64_t evaluated_before = stats_.evaluated;
  plateau_too_large_ = false;
  for (uint32_t node = 0; node < registry_.size(); ++node) {
    if (plateau_limit_ > 0 && stats_.evaluated - evaluated_before > plateau_limit_) {
      plateau_too_large_ = true;
      return false;
    }
    ++stats_.expanded;
    for (uint32_t k = ops_start_[node]; k < ops_start_[node + 1]; ++k) {
      const int op = ops_[k];
      applyOperator(task_, op, registry_.get(node), scratch_.data(), registry_.words());
      ++stats_.generated;
      auto [id, fresh] = registry_.insert(scratch_.data());
      if (!fresh) continue;
      parent_.push_back(node);
      via_.push_back(op);
      int h = evaluate(scratch_.data());
      if (h != Heuristic::kDeadEnd && added_goal_deletion_ && deletesAddedGoal(op)) {
        ++pruned_;
        h = Heuristic::kDeadEnd;
      }
      if (h != Heuristic::kDeadEnd && h < h_start) {
        // Commit to the path start -> id.
        std::vector<int> path;
        for (uint32_t n = id; n != 0; n = parent_[n]) path.push_back(via_[n]);
        plan_.insert(plan_.end(), path.rbegin(), path.rend());
        current_.assign(scratch_.begin(), scratch_.end());
        collectOperators(current_.data(), current_ops_);
        h_better = h;
        return true;
      }
      if (h == Heuristic::kDeadEnd) {
        ops_start_.push_back(uint32_t(ops_.size()));  // nothing to try from a dead end
        continue;
      }
      collectOperators(scratch_.data(), succ_ops_);
      ops_.insert(ops_.end(), succ_ops_.begin(), succ_ops_.end());
      ops_start_.push_back(uint32_t(ops_.size()));
    }
  }
  return false;
}

}  // namespace planner
}  // namespace iropro

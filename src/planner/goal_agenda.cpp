#include "iropro/planner/goal_agenda.h"

#include <algorithm>

#include "iropro/planner/pair_reachability.h"

namespace iropro {
namespace planner {

GoalAgenda::GoalAgenda(const GroundTask& task, SearchLimits* limits, double max_pair_work, double max_estimate_work) {
  const std::vector<int>& goals = task.goalFacts();
  const int n = int(goals.size());
  before_.assign(size_t(n), {});
  if (n > 1) {
    if (PairReachability::estimatedWork(task) <= max_pair_work) {
      orderByMutexes(task, limits);
      used_mutexes_ = true;
    } else if (double(n) * double(task.numOperators() + task.numFacts()) <= max_estimate_work) {
      orderByEstimate(task, limits);
    }
  }
  layer(goals);
}

void GoalAgenda::orderByMutexes(const GroundTask& task, SearchLimits* limits) {
  const std::vector<int>& goals = task.goalFacts();
  const int n = int(goals.size());
  PairReachability pairs(task, limits);
  std::vector<std::vector<int>> achievers(size_t(task.numFacts()));
  for (int o = 0; o < task.numOperators(); ++o)
    for (int f : task.adds(o)) achievers[f].push_back(o);
  for (int a = 0; a < n; ++a) {
    if (limits) limits->check();
    const int A = goals[a];
    for (int b = 0; b < n; ++b) {
      const int B = goals[b];
      if (b == a || !pairs.together(A, B)) continue;  // never together: the goal is unreachable anyway
      bool achievable_with_a = false;
      for (int o : achievers[B]) {
        bool keeps = true;
        for (int f : task.deletes(o)) keeps = keeps && f != A;
        for (int p : task.preconditions(o)) keeps = keeps && pairs.together(A, p);
        if (keeps) {
          achievable_with_a = true;
          break;
        }
      }
      if (!achievable_with_a) {
        before_[a].push_back(b);
        ++orderings_;
      }
    }
  }
}

void GoalAgenda::orderByEstimate(const GroundTask& task, SearchLimits* limits) {
  const std::vector<int>& goals = task.goalFacts();
  const int n = int(goals.size());
  const int nf = task.numFacts(), no = task.numOperators();
  std::vector<std::vector<int>> achievers(nf), deleters(nf), pre_of(nf);
  for (int o = 0; o < no; ++o) {
    for (int f : task.adds(o)) achievers[f].push_back(o);
    for (int f : task.deletes(o)) deleters[f].push_back(o);
    for (int f : task.preconditions(o)) pre_of[f].push_back(o);
  }
  std::vector<char> init(nf, 0), reached(nf), forbidden(no, 0);
  for (int f : task.initialFacts()) init[f] = 1;
  std::vector<int> add_count(nf, 0), del_count(nf, 0), counter(no), agenda, touched;
  for (int a = 0; a < n; ++a) {
    if (limits) limits->checkNow();
    const int A = goals[a];
    const int k = int(achievers[A].size());
    if (k == 0) continue;  // true from the start and never re-achieved: nothing to order
    touched.clear();
    for (int o : achievers[A]) {
      for (int f : task.adds(o)) {
        if (add_count[f] == 0 && del_count[f] == 0) touched.push_back(f);
        ++add_count[f];
      }
      for (int f : task.deletes(o)) {
        if (add_count[f] == 0 && del_count[f] == 0) touched.push_back(f);
        ++del_count[f];
      }
    }
    std::fill(reached.begin(), reached.end(), 0);
    agenda.clear();
    auto reach = [&](int f) {
      if (!reached[f]) {
        reached[f] = 1;
        agenda.push_back(f);
      }
    };
    for (int f = 0; f < nf; ++f)
      if (init[f] && del_count[f] < k) reach(f);
    for (int f : touched)
      if (add_count[f] == k) reach(f);
    for (int f : touched) add_count[f] = del_count[f] = 0;
    reach(A);
    for (int o : deleters[A]) forbidden[o] = 1;
    auto fire = [&](int o) {
      if (!forbidden[o])
        for (int f : task.adds(o)) reach(f);
    };
    for (int o = 0; o < no; ++o) {
      counter[o] = task.preconditions(o).size();
      if (counter[o] == 0) fire(o);
    }
    for (size_t h = 0; h < agenda.size(); ++h)
      for (int o : pre_of[agenda[h]])
        if (--counter[o] == 0) fire(o);
    for (int o : deleters[A]) forbidden[o] = 0;
    for (int b = 0; b < n; ++b)
      if (b != a && !reached[goals[b]]) {
        before_[a].push_back(b);
        ++orderings_;
      }
  }
}

void GoalAgenda::layer(const std::vector<int>& goals) {
  const int n = int(goals.size());
  if (n == 0) {
    groups_.push_back({});
    return;
  }
  // A goal goes one layer above every goal that must precede it. Longest-path layering by
  // repeated relaxation; on a cycle the layers would climb forever, so they are capped at n - 1
  // and the goals of a cycle meet in the top layers.
  std::vector<int> level(size_t(n), 0);
  for (int round = 0; round < n; ++round) {
    bool changed = false;
    for (int a = 0; a < n; ++a)
      for (int b : before_[a])
        if (level[a] < std::min(level[b] + 1, n - 1)) {
          level[a] = std::min(level[b] + 1, n - 1);
          changed = true;
        }
    if (!changed) break;
  }
  const int top = *std::max_element(level.begin(), level.end());
  groups_.assign(size_t(top) + 1, {});
  for (int a = 0; a < n; ++a) groups_[size_t(level[a])].push_back(goals[a]);
  groups_.erase(std::remove_if(groups_.begin(), groups_.end(), [](const std::vector<int>& g) { return g.empty(); }),
                groups_.end());
}

}  // namespace planner
}  // namespace iropro

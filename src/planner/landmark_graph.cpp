#include "iropro/planner/landmark_graph.h"

#include <algorithm>

namespace iropro {
namespace planner {

int LandmarkGraph::add(int fact, bool goal) {
  int& lm = landmark_of_[size_t(fact)];
  if (lm >= 0) {
    if (goal) is_goal_[size_t(lm)] = 1;
    return lm;
  }
  lm = int(fact_.size());
  fact_.push_back(fact);
  is_goal_.push_back(goal ? 1 : 0);
  parents_.emplace_back();
  children_.emplace_back();
  return lm;
}

bool LandmarkGraph::isAncestor(int a, int b) const {
  // Is `a` before `b` already (a path of parents from b to a)? Then b -> a would close a cycle.
  std::vector<int> todo{b};
  std::vector<char> seen(fact_.size(), 0);
  while (!todo.empty()) {
    const int x = todo.back();
    todo.pop_back();
    if (x == a) return true;
    if (seen[size_t(x)]) continue;
    seen[size_t(x)] = 1;
    for (int p : parents_[size_t(x)]) todo.push_back(p);
  }
  return false;
}

void LandmarkGraph::reachableWithout(int fact, std::vector<char>& reached) {
  const int no = task_.numOperators();
  reached.assign(size_t(task_.numFacts()), 0);
  queue_.clear();
  for (int o = 0; o < no; ++o) counter_[size_t(o)] = task_.preconditions(o).size();
  auto reach = [&](int f) {
    if (reached[size_t(f)]) return;
    reached[size_t(f)] = 1;
    queue_.push_back(f);
  };
  // Operators without preconditions, then the initial facts, then the queue.
  auto fire = [&](int o) {
    for (int a : task_.adds(o))
      if (a == fact) return;  // an achiever of `fact`: left out
    for (int a : task_.adds(o)) reach(a);
  };
  for (int o = 0; o < no; ++o)
    if (counter_[size_t(o)] == 0) fire(o);
  for (int f : task_.initialFacts()) reach(f);
  for (size_t i = 0; i < queue_.size(); ++i) {
    if (limits_) limits_->check();
    for (int o : pre_of_[queue_[i]])
      if (--counter_[size_t(o)] == 0) fire(o);
  }
}

LandmarkGraph::LandmarkGraph(const GroundTask& task, SearchLimits* limits) : task_(task), limits_(limits) {
  const int nf = task.numFacts(), no = task.numOperators();
  landmark_of_.assign(size_t(nf), -1);
  achievers_ = invertIdLists(task.add, nf);
  pre_of_ = invertIdLists(task.pre, nf);
  counter_.assign(size_t(no), 0);
  std::vector<char> initially(size_t(nf), 0);
  for (int f : task.initialFacts()) initially[size_t(f)] = 1;

  std::vector<int> todo;
  for (int g : task.goalFacts()) todo.push_back(add(g, true));
  std::vector<char> reached;
  std::vector<int> shared, first;
  for (size_t i = 0; i < todo.size(); ++i) {
    const int lm = todo[i];
    const int f = fact_[size_t(lm)];
    if (initially[size_t(f)]) continue;
    reachableWithout(f, reached);
    first.clear();
    for (int o : achievers_[f]) {
      bool ok = true;
      for (int p : task.preconditions(o)) ok = ok && reached[size_t(p)];
      if (ok) first.push_back(o);
    }
    if (first.empty()) continue;  // relaxed-unreachable: the grounder would have said so
    shared.assign(task.preconditions(first[0]).begin(), task.preconditions(first[0]).end());
    std::sort(shared.begin(), shared.end());
    for (size_t k = 1; k < first.size() && !shared.empty(); ++k) {
      std::vector<int> pre(task.preconditions(first[k]).begin(), task.preconditions(first[k]).end());
      std::sort(pre.begin(), pre.end());
      std::vector<int> both;
      std::set_intersection(shared.begin(), shared.end(), pre.begin(), pre.end(), std::back_inserter(both));
      shared.swap(both);
    }
    for (int p : shared) {
      if (p == f) continue;
      const bool fresh = landmark_of_[size_t(p)] < 0;
      const int plm = add(p, false);
      std::vector<int>& ps = parents_[size_t(lm)];
      if (std::find(ps.begin(), ps.end(), plm) == ps.end() && !isAncestor(lm, plm)) {
        ps.push_back(plm);
        children_[size_t(plm)].push_back(lm);
        ++orderings_;
      }
      if (fresh) todo.push_back(plm);
    }
  }
  added_by_.assign(size_t(no), {});
  for (int o = 0; o < no; ++o)
    for (int a : task.adds(o))
      if (landmark_of_[size_t(a)] >= 0) added_by_[size_t(o)].push_back(landmark_of_[size_t(a)]);
}

}  // namespace planner
}  // namespace iropro

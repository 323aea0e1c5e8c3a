#include "iropro/planner/ff_heuristic.h"

#include <algorithm>
#include <stdexcept>

namespace iropro {
namespace planner {

FFHeuristic::FFHeuristic(const GroundTask& task) : task_(task), words_(std::max(1, stateWords(task.numFacts()))) {
  const int nf = task.numFacts(), no = task.numOperators();
  IdLists pre_of = invertIdLists(task.pre, nf);
  add_of_ = invertIdLists(task.add, nf);
  users_ = pre_of.data;
  facts_.resize(size_t(nf));
  for (int f = 0; f < nf; ++f) facts_[f] = FactNode{0, 0, pre_of.start[f], pre_of.start[f + 1]};
  ops_.resize(size_t(no) + 1);  // one more: its add_begin ends the last operator's adds
  add_data_.reserve(task.add.data.size());
  for (int o = 0; o < no; ++o) {
    if (task.preconditions(o).size() > 32767) throw std::length_error("an operator with more than 32767 preconditions");
    ops_[o] = OpNode{0, 0, 0, int16_t(task.preconditions(o).size()), int32_t(add_data_.size())};
    for (int a : task.adds(o)) add_data_.push_back(a);
    if (ops_[o].num_pre == 0) no_pre_ops_.push_back(o);
  }
  ops_[no] = OpNode{0, 0, 0, 0, int32_t(add_data_.size())};
  is_goal_.assign(size_t(nf), 0);
  setGoal(task.goalFacts());
  goal_stamp_.assign(size_t(nf), 0);
  mark_stamp_.assign(size_t(nf), 0);
  mark_level_.assign(size_t(nf), 0);
  used_stamp_.assign(size_t(no), 0);
  helpful_stamp_.assign(size_t(no), 0);
  avail_mark_.assign(size_t(nf), 0);
  gone_mark_.assign(size_t(nf), 0);
}

void FFHeuristic::setGoal(const std::vector<int>& goal_facts) {
  for (int g : goal_) is_goal_[g] = 0;
  goal_ = goal_facts;
  for (int g : goal_) is_goal_[g] = 1;
}

void FFHeuristic::nextStamp() {
  if (++stamp_ != 0) return;
  // Wrapped around after 4 billion evaluations: forget all stamps once.
  for (auto* v : {&goal_stamp_, &mark_stamp_, &used_stamp_, &helpful_stamp_}) std::fill(v->begin(), v->end(), 0u);
  for (OpNode& n : ops_) n.stamp = 0;
  for (FactNode& n : facts_) n.stamp = 0;
  stamp_ = 1;
}

int FFHeuristic::evaluate(const StateWord* state) {
  nextStamp();
  helpful_.clear();
  relaxed_plan_.clear();
  const uint32_t stamp = stamp_;
  int goals_left = int(goal_.size());
  layer_.clear();
  next_layer_.clear();
  FactNode* const facts = facts_.data();
  OpNode* const ops = ops_.data();
  const int* const users = users_.data();
  const int* const adds = add_data_.data();
  const char* const is_goal = is_goal_.data();
  for (int w = 0; w < words_; ++w) {
    StateWord bits = state[w];
    while (bits) {
      const int f = w * 64 + __builtin_ctzll(bits);
      bits &= bits - 1;
      facts[f].stamp = stamp;
      facts[f].level = 0;
      layer_.push_back(f);
      goals_left -= is_goal[f];
    }
  }
  if (goals_left == 0) return 0;

  auto fire = [&](OpNode& op, int level) {
    op.level = level;
    for (const int *a = adds + op.add_begin, *e = adds + (&op + 1)->add_begin; a != e; ++a) {
      FactNode& fn = facts[*a];
      if (fn.stamp == stamp) continue;
      fn.stamp = stamp;
      fn.level = level + 1;
      next_layer_.push_back(*a);
      goals_left -= is_goal[*a];
    }
  };
  for (int o : no_pre_ops_) {
    ops[o].stamp = stamp;
    ops[o].counter = 0;
    fire(ops[o], 0);
  }
  int level = 0;
  for (;;) {
    for (int f : layer_) {
      const FactNode& fn = facts[f];
      work_ += uint64_t(fn.user_end - fn.user_begin) + 1;
      for (const int *u = users + fn.user_begin, *e = users + fn.user_end; u != e; ++u) {
        OpNode& op = ops[*u];
        if (op.stamp != stamp) {
          op.stamp = stamp;
          op.counter = op.num_pre;
        }
        if (--op.counter == 0) fire(op, level);
      }
    }
    if (goals_left == 0) break;
    if (next_layer_.empty()) return kDeadEnd;
    layer_.swap(next_layer_);
    next_layer_.clear();
    ++level;
  }
  return extractRelaxedPlan(level + 1);
}

int FFHeuristic::extractRelaxedPlan(int top_level) {
  if (int(goals_at_.size()) <= top_level) goals_at_.resize(size_t(top_level) + 1);
  for (int l = 0; l <= top_level; ++l) goals_at_[l].clear();
  for (int g : goal_) {
    const int l = facts_[g].level;
    if (l > 0 && goal_stamp_[g] != stamp_) {
      goal_stamp_[g] = stamp_;
      goals_at_[l].push_back(g);
    }
  }
  // A selected operator of level l-1 makes its adds true at layer l: a goal of layer l that one of
  // them adds needs no achiever of its own. (Adds are not counted at layer l-1 as well: an operator
  // cannot supply the preconditions of its neighbours in the same layer, so the result is always a
  // real relaxed plan.) Operators selected so far are of level >= l-1, so "<= l" means "== l".
  auto markedTrueAt = [&](int f, int t) { return mark_stamp_[f] == stamp_ && mark_level_[f] <= t; };
  for (int l = top_level; l >= 1; --l) {
    // goals_at_[l] does not grow while layer l is processed: new subgoals are below l.
    for (size_t gi = 0; gi < goals_at_[l].size(); ++gi) {
      const int g = goals_at_[l][gi];
      if (markedTrueAt(g, l)) continue;
      int best = -1, best_difficulty = 0;
      for (int o : add_of_[g]) {
        if (!opReached(o) || ops_[o].level != l - 1) continue;
        int difficulty = 0;
        for (int p : task_.preconditions(o)) difficulty += facts_[p].level;
        if (best < 0 || difficulty < best_difficulty) {
          best = o;
          best_difficulty = difficulty;
        }
      }
      // best >= 0 always: g got level l from some operator of level l-1.
      if (used_stamp_[best] != stamp_) {
        used_stamp_[best] = stamp_;
        relaxed_plan_.push_back(best);
      }
      for (int p : task_.preconditions(best)) {
        const int pl = facts_[p].level;
        if (pl == 0 || goal_stamp_[p] == stamp_) continue;
        goal_stamp_[p] = stamp_;
        goals_at_[pl].push_back(p);
      }
      for (int a : task_.adds(best)) {
        if (mark_stamp_[a] != stamp_ || mark_level_[a] > l) {
          mark_stamp_[a] = stamp_;
          mark_level_[a] = l;
        }
      }
    }
  }
  if (compute_helpful_ && top_level >= 1) collectHelpful();
  return int(relaxed_plan_.size());
}

void FFHeuristic::collectHelpful() {
  // Order matters to enforced hill-climbing, which takes the first successor that improves h.
  // First come the relaxed-plan operators of layer 0 after which the rest of the relaxed plan is
  // still a relaxed plan (so h is bound to drop by one), then the other relaxed-plan operators of
  // layer 0, then the remaining operators that add a fact the relaxed plan needs at layer 1.
  // The check replays the relaxed plan layer by layer: cheap next to a heuristic evaluation.
  by_level_.clear();
  for (int o : relaxed_plan_) by_level_.push_back(o);
  std::sort(by_level_.begin(), by_level_.end(), [&](int a, int b) { return ops_[a].level < ops_[b].level; });
  auto keepsRelaxedPlan = [&](int cand) {
    if (++check_stamp_ == 0) {
      std::fill(avail_mark_.begin(), avail_mark_.end(), 0u);
      std::fill(gone_mark_.begin(), gone_mark_.end(), 0u);
      check_stamp_ = 1;
    }
    for (int d : task_.deletes(cand)) gone_mark_[d] = check_stamp_;
    for (int a : task_.adds(cand)) avail_mark_[a] = check_stamp_;
    auto holds = [&](int f) {
      return avail_mark_[f] == check_stamp_ ||
             (facts_[f].stamp == stamp_ && facts_[f].level == 0 && gone_mark_[f] != check_stamp_);
    };
    // Operators of one layer only need facts of lower layers, so their adds can be made available
    // as soon as each is checked.
    for (int o : by_level_) {
      if (o == cand) continue;
      for (int p : task_.preconditions(o))
        if (!holds(p)) return false;
      for (int a : task_.adds(o)) avail_mark_[a] = check_stamp_;
    }
    for (int g : goal_)
      if (!holds(g)) return false;
    return true;
  };
  for (int o : by_level_) {
    if (ops_[o].level != 0) break;
    if (keepsRelaxedPlan(o)) {
      helpful_stamp_[o] = stamp_;
      helpful_.push_back(o);
    }
  }
  for (int o : by_level_) {
    if (ops_[o].level != 0) break;
    if (helpful_stamp_[o] != stamp_) {
      helpful_stamp_[o] = stamp_;
      helpful_.push_back(o);
    }
  }
  for (int g : goals_at_[1])
    for (int o : add_of_[g])
      if (opReached(o) && ops_[o].level == 0 && helpful_stamp_[o] != stamp_) {
        helpful_stamp_[o] = stamp_;
        helpful_.push_back(o);
      }
}

}  // namespace planner
}  // namespace iropro

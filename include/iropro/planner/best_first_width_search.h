#pragma once
// Best-first width search, BFWS(f5) of Lipovetzky and Geffner (2017): a best-first search that
// prefers novel states over states that merely look closer to the goal. A state is ranked by
//   w  its novelty (1, 2, or 3 for "more") among the states generated before it that have the
//      same #g and #r, and then
//   #g the number of goal facts it lacks,
// first in first out among equals. #r counts the facts of a relaxed plan that the path has made
// true since its last state with fewer open goals than its parent (the "anchor"; the relaxed
// plan is h_FF's from there, so h_FF is computed only where #g falls).
//
// Why it is here: on tasks whose relaxed plans mislead (childsnack's sandwiches that must be
// made gluten-free before anything counts, barman's shakers), h_FF-guided searches sit on huge
// plateaus; ranking by novelty explores them systematically instead. By default every new state
// enters the open list (the "more than 2" states last), so the search is complete, and running
// out of states proves the task unsolvable (dead ends are pruned only where h_FF proves them).
// With setPruneAbove(k) states of novelty above k are dropped unstored (k-BFWS): far less
// memory on tasks with many successors, but running out of states then only means "gave up".
#include <cstdint>
#include <vector>

#include "iropro/planner/bucket_queue.h"
#include "iropro/planner/ff_heuristic.h"
#include "iropro/planner/novelty_table.h"
#include "iropro/planner/search_engine.h"
#include "iropro/planner/state_registry.h"
#include "iropro/planner/successor_generator.h"

namespace iropro {
namespace planner {

class BestFirstWidthSearch : public SteppableSearch {
 public:
  /// `heuristic` gives the relaxed plans (its relaxedPlan() after each evaluation).
  BestFirstWidthSearch(const GroundTask& task, FFHeuristic& heuristic, SearchLimits& limits);

  void begin() override;
  bool step(uint64_t expansions) override;
  std::string name() const override { return "best-first width search"; }
  uint64_t work() const override {
    return stats_.generated + ff_.work() + novelty_.work() + (measure_ ? measure_->work() : 0);
  }

  /// Widths told apart: 1 or 2 (default 2).
  void setMaxWidth(int width) { novelty_.setMaxWidth(width); }
  /// Bytes for the pair tables of width 2 (default 256 MB).
  void setPairBudget(size_t bytes) { novelty_.setPairBudget(bytes); }
  /// Measures progress with `h` (e.g. the landmark count, path-dependent heuristics welcome)
  /// instead of the number of open goals: #g in the ranking and the partitions becomes h.
  void setProgressMeasure(Heuristic* h) { measure_ = h; }
  /// Checks every state it keeps for a dead end with h_FF, not only the anchors (default off: an
  /// h_FF evaluation per state kept made barman eight times slower, and childsnack, whose wasted
  /// gluten-free bread makes whole subtrees dead, was not solved with it either).
  void setCheckDeadEnds(bool on) { check_dead_ends_ = on; }
  /// Drops states of novelty above `width` (1 or 2); 0 (the default) keeps every state.
  void setPruneAbove(int width) { prune_above_ = width; }
  /// States dropped for their novelty so far.
  uint64_t pruned() const { return pruned_; }

 private:
  struct Node {
    uint32_t parent;
    int op;
    int32_t open_goals;  // #g
    int32_t achieved;    // #r
    uint32_t anchor;     // index into anchor_facts_
    uint64_t bits;       // offset of its #r bitset in bits_
  };

  /// Stores state `s` (not seen before) reached from `parent` by `op` (op < 0: the initial state)
  /// and queues it, unless it is a proved dead end or pruned for its novelty.
  void addState(uint32_t parent, int op, const StateWord* s);
  /// #g: open goals, or the progress measure (a dead end: kDeadEnd).
  int openGoals(uint32_t parent, int op, const StateWord* s);
  void trueFacts(const StateWord* s, std::vector<int>& out) const;
  void extractPlan(uint32_t goal_id);

  FFHeuristic& ff_;
  StateRegistry registry_;
  SuccessorGenerator successors_;
  NoveltyTable novelty_;
  BucketQueue<uint32_t> open_;
  std::vector<Node> nodes_;
  std::vector<uint64_t> bits_;
  /// Per anchor: the facts the relaxed plan adds (ascending); a node's #r bit k stands for the
  /// k-th of its anchor's facts.
  std::vector<std::vector<int>> anchor_facts_;
  int best_goals_ = 0;
  int prune_above_ = 0;
  bool check_dead_ends_ = false;
  int stride_ = 0;  // open list key: (width - 1) * stride_ + #g
  Heuristic* measure_ = nullptr;
  uint64_t pruned_ = 0;
  std::vector<int> applicable_, facts_, added_, anchor_;
  std::vector<char> is_goal_;
  std::vector<StateWord> scratch_;
};

}  // namespace planner
}  // namespace iropro

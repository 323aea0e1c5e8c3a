#pragma once
// The landmark count (LAMA's heuristic): how many landmarks are still to be reached, plus those
// reached but needed again. It is path-dependent: a landmark counts as reached ("accepted") in a
// state when it became true on the path to it with all its parents accepted before, so the search
// passes each state's parent (Heuristic::reachedState) and this class keeps one bitset of accepted
// landmarks per search state. Needed again: accepted, false now, and a goal or greedy-necessarily
// before a landmark not yet accepted.
//
// Preferred operators: applicable operators that reach a landmark whose parents are all accepted
// (the next landmarks in the order), or a landmark needed again.
#include <memory>
#include <string>
#include <vector>

#include "iropro/planner/heuristic.h"
#include "iropro/planner/landmark_graph.h"
#include "iropro/planner/successor_generator.h"

namespace iropro {
namespace planner {

class LandmarkCountHeuristic : public Heuristic {
 public:
  LandmarkCountHeuristic(const GroundTask& task, std::shared_ptr<const LandmarkGraph> graph);

  /// Uses the accepted set of the state last passed to reachedInitialState / reachedState; a
  /// state never passed counts as reached from nowhere (only landmarks true in it are accepted).
  int evaluate(const StateWord* state) override;
  const std::vector<int>& helpfulOperators() const override { return preferred_; }
  void setGoal(const std::vector<int>& goal_facts) override;
  std::string name() const override { return "landmark count"; }
  uint64_t work() const override { return work_; }

  void reachedInitialState(uint32_t id, const StateWord* state) override;
  void reachedState(uint32_t parent, int op, uint32_t id, const StateWord* state) override;

  const LandmarkGraph& graph() const { return *graph_; }
  /// Preferred operators on or off (default on; a search that does not use them saves the time).
  void setComputePreferred(bool on) { compute_preferred_ = on; }

 private:
  uint64_t* accepted(uint32_t id) { return accepted_.data() + size_t(id) * size_t(words_); }
  bool isAccepted(const uint64_t* a, int lm) const { return (a[lm >> 6] >> (lm & 63)) & 1u; }
  static void accept(uint64_t* a, int lm) { a[lm >> 6] |= uint64_t(1) << (lm & 63); }
  void ensure(uint32_t id);

  const GroundTask& task_;
  std::shared_ptr<const LandmarkGraph> graph_;
  SuccessorGenerator successors_;
  int words_;
  std::vector<uint64_t> accepted_;  // per state id
  uint32_t current_ = UINT32_MAX;   // id whose accepted set evaluate() uses
  bool compute_preferred_ = true;
  uint64_t work_ = 0;
  std::vector<uint64_t> scratch_;
  std::vector<char> goal_lm_, wanted_;
  std::vector<int> preferred_, applicable_;
};

}  // namespace planner
}  // namespace iropro

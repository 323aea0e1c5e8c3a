#pragma once
// A portfolio that splits the time between searches without guessing in advance which one the
// task needs: the searches take turns, each keeping its states between turns, until one finds a
// plan or a complete one proves there is none. A search that gives up leaves the time to the
// others. Against the winner alone this costs the others' turns (about half the time for two
// equal shares); it never loses a task only because a split was fixed too early.
//
// Turns are measured in work (SteppableSearch::work: facts and operators the heuristics visit,
// tuples the novelty tables check, states generated), not in seconds: the same task always gives
// the same plan, whatever the load of the machine, and the split still follows the time each
// search costs (counting expansions would not: one expansion of the width search costs a fifth
// of the landmark search's on hanoi and seven times it on childsnack). The searches share one
// SearchLimits: the memory limit is for all of them together.
#include <cstdint>
#include <vector>

#include "iropro/planner/search_engine.h"

namespace iropro {
namespace planner {

class InterleavedSearch : public SearchEngine {
 public:
  /// `primary`: the heuristic whose value statistics().initial_h reports (the first search's).
  InterleavedSearch(const GroundTask& task, Heuristic& primary, SearchLimits& limits);

  /// Adds a search with this share of the work (> 0).
  void add(SteppableSearch* search, double share = 1.0);
  /// Work of one turn of a search with share 1 (default 1000000: 2 to 10 ms here).
  void setTurnWork(uint64_t work) { turn_work_ = work > 0 ? work : 1; }

  SearchStatus search() override;
  std::string name() const override;
  /// The search that settled the outcome (null before search() ends).
  const SearchEngine* winner() const { return winner_; }

 private:
  struct Part {
    SteppableSearch* search;
    double share;
    bool running;
    uint64_t chunk;  // steps per call of step(), adapted to the work they cost
  };
  /// One turn of `p`; true when it settled the outcome.
  bool turn(Part& p);
  void collectStatistics();

  std::vector<Part> parts_;
  uint64_t turn_work_ = 1000000;
  const SearchEngine* winner_ = nullptr;
};

}  // namespace planner
}  // namespace iropro

#pragma once
// The common face of the search algorithms: run, then read the plan and the counts. Budgets are
// enforced through SearchLimits (LimitExceeded propagates out of search()); the counts stay
// readable afterwards, so a time-out still reports how far the search got.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "iropro/planner/ground_task.h"
#include "iropro/planner/heuristic.h"
#include "iropro/planner/search_limits.h"

namespace iropro {
namespace planner {

enum class SearchStatus {
  kSolved,     ///< plan() reaches the goal
  kFailed,     ///< an incomplete search gave up (says nothing about solvability)
  kExhausted,  ///< a complete search visited every reachable state: no plan exists
};

struct SearchStatistics {
  uint64_t expanded = 0;   ///< states whose successors were generated
  uint64_t evaluated = 0;  ///< heuristic evaluations
  uint64_t generated = 0;  ///< successor states produced (duplicates included)
  uint64_t dead_ends = 0;  ///< states the heuristic proved dead
  int initial_h = -1;

  void add(const SearchStatistics& o) {
    expanded += o.expanded;
    evaluated += o.evaluated;
    generated += o.generated;
    dead_ends += o.dead_ends;
  }
};

/// One line of progress for a human ("h = 7 at depth 3, 120 states").
using ProgressCallback = std::function<void(const std::string&)>;

class SearchEngine {
 public:
  SearchEngine(const GroundTask& task, Heuristic& heuristic, SearchLimits& limits)
      : task_(task), heuristic_(heuristic), limits_(limits) {}
  virtual ~SearchEngine() = default;

  virtual SearchStatus search() = 0;
  virtual std::string name() const = 0;

  /// Operator ids from the initial state to the goal (valid after kSolved).
  const std::vector<int>& plan() const { return plan_; }
  const SearchStatistics& statistics() const { return stats_; }
  void setProgressCallback(ProgressCallback cb) { progress_ = std::move(cb); }

 protected:
  void report(const std::string& line) const {
    if (progress_) progress_(line);
  }
  int evaluate(const StateWord* s) {
    limits_.check();
    ++stats_.evaluated;
    const int h = heuristic_.evaluate(s);
    if (h == Heuristic::kDeadEnd) ++stats_.dead_ends;
    return h;
  }

  const GroundTask& task_;
  Heuristic& heuristic_;
  SearchLimits& limits_;
  std::vector<int> plan_;
  SearchStatistics stats_;
  ProgressCallback progress_;
};

/// A search that can run in slices, so that several can share one budget (InterleavedSearch):
/// begin() once, then step() until it says the search has ended; status() tells how. search()
/// runs it in one go.
class SteppableSearch : public SearchEngine {
 public:
  using SearchEngine::SearchEngine;
  SearchStatus search() final {
    begin();
    while (!step(UINT64_MAX)) {
    }
    return status_;
  }
  /// Sets up the initial state (its evaluation may already end the search).
  virtual void begin() = 0;
  /// Up to `expansions` more expansions; true when the search has ended.
  virtual bool step(uint64_t expansions) = 0;
  SearchStatus status() const { return status_; }
  /// Effort so far in elementary steps (its heuristics' Heuristic::work, plus one per state
  /// generated): what InterleavedSearch shares out.
  virtual uint64_t work() const { return stats_.generated; }

 protected:
  /// Ends the search with `status` (step() then returns true).
  bool finish(SearchStatus status) {
    status_ = status;
    done_ = true;
    return true;
  }
  bool done_ = false;
  SearchStatus status_ = SearchStatus::kFailed;
};

}  // namespace planner
}  // namespace iropro

#pragma once
// The planner as one call: PDDL text in, an outcome out. Parse, ground (relaxed reachability may
// already prove the task unsolvable), then FF's strategy: enforced hill-climbing with helpful
// operators, and if that gives up, a complete greedy best-first search. In optimal mode an A*
// search with an admissible heuristic runs first, within a time budget of its own. Every way of not finding a
// plan is a distinct outcome, and the ones that mean "no plan" carry hint material.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "iropro/planner/grounder.h"
#include "iropro/planner/search_engine.h"

namespace iropro {
namespace planner {

/// Numbered as in srv/Plan.srv.
enum class PlanOutcome : uint8_t {
  kPlanFound = 0,
  kEmptyPlan = 1,   ///< the goal holds in the initial state
  kUnsolvable = 2,  ///< proved: relaxed reachability, or a complete search ran out of states
  kTimeLimit = 3,
  kMemoryLimit = 4,
  kParseError = 5,  ///< message says file, line, column and what was expected
};
const char* outcomeName(PlanOutcome outcome);

struct PlanStep {
  std::string action;             ///< the domain's spelling
  std::vector<std::string> args;  ///< the problem's spelling
  /// "(move-grip obj1 posA posB)"
  std::string pddl() const;
};

struct PlannerOptions {
  double time_limit_s = 0;          ///< <= 0: none
  std::size_t memory_limit_mb = 0;  ///< 0: none (resident set size of the whole process)
  bool enforced_hill_climbing = true;
  bool helpful_pruning = true;      ///< EHC looks at helpful operators only (FF's default)
  bool added_goal_deletion = true;  ///< EHC's goal-ordering pruning (FF's default)
  bool goal_agenda = true;          ///< EHC reaches ordered groups of goals one after another
  uint64_t plateau_limit = 20000;   ///< EHC hands over after a plateau this large (0 = never)
  bool best_first_fallback = true;  ///< the complete search after EHC gives up
  /// The complete search: greedy best-first on h_FF (FF's), LAMA's lazy greedy search on h_FF
  /// and the landmark count with preferred operators, best-first width search (novelty first),
  /// or the last two in turns (an interleaved portfolio).
  enum class CompleteSearch { kGreedyFF, kLandmarks, kWidth, kLandmarksAndWidth };
  CompleteSearch complete_search = CompleteSearch::kGreedyFF;
  /// The portfolio's split: the width search's share of the work, against 1 for the landmark
  /// search (InterleavedSearch: work is counted, not seconds, so the plan does not depend on the
  /// load of the machine).
  double width_share = 0.5;
  /// The width search drops states of novelty above this (1 or 2; 0 = keeps all, complete;
  /// -1 = 2 in the portfolio, where the landmark search stays complete, and 0 alone).
  int width_prune_above = -1;
  /// The width search measures progress by the landmark count instead of the open goals (1), or
  /// not (0); -1 = in the portfolio yes (its landmarks are there already), alone no.
  int width_landmarks = -1;
  /// The width search checks every state it keeps for a dead end (h_FF), not only its anchors.
  bool width_dead_ends = false;
  /// A shortest plan: A* with an admissible heuristic first; when it runs out of its budget the
  /// satisficing search above takes over (PlannerResult::optimal says which one answered).
  bool optimal = false;
  /// Seconds for the optimal search (<= 0: no budget of its own). With a time limit it never
  /// gets more than half of it, so the satisficing fallback always has time.
  double optimal_time_limit_s = 0;
  /// Seconds to spend shortening a satisficing plan (weighted A* with falling weights, bounded by
  /// the best plan so far, then A* on LM-cut; stops early once the plan is proved shortest).
  /// Never more than what is left of the time limit. 0 = keep the first plan.
  double improve_time_s = 0;
  enum class OptimalHeuristic { kLmCut, kHMax };
  OptimalHeuristic optimal_heuristic = OptimalHeuristic::kLmCut;

  /// The optimal search's time budget in seconds (<= 0: none): optimal_time_limit_s, cut down
  /// to half of time_limit_s when there is a time limit (and taking that half when
  /// optimal_time_limit_s has no budget of its own).
  double optimalBudgetSeconds() const {
    double budget = optimal_time_limit_s;
    if (time_limit_s > 0 && (budget <= 0 || budget > time_limit_s / 2)) budget = time_limit_s / 2;
    return budget;
  }
};

struct PlannerResult {
  PlanOutcome outcome = PlanOutcome::kParseError;
  std::vector<PlanStep> steps;
  std::string message;
  std::vector<std::string> warnings;
  std::vector<std::string> unreachable_goals;
  std::vector<std::string> impossible_actions;
  double seconds = 0;
  double parse_seconds = 0, ground_seconds = 0, search_seconds = 0;
  SearchStatistics search;
  GroundingStatistics grounding;
  std::string solved_by;  ///< which stage settled the outcome
  bool optimal = false;   ///< the plan is proved shortest (A* finished, or the plan is empty)
};

class Planner {
 public:
  explicit Planner(PlannerOptions options = {}) : options_(options) {}
  void setProgressCallback(ProgressCallback cb) { progress_ = std::move(cb); }

  /// Never throws for bad input: errors come back as kParseError (or a limit outcome).
  PlannerResult solve(std::string_view domain_text, const std::string& domain_source, std::string_view problem_text,
                      const std::string& problem_source) const;

 private:
  void report(const std::string& line) const {
    if (progress_) progress_(line);
  }
  void search(const std::shared_ptr<const GroundTask>& task, SearchLimits& limits, PlannerResult& r) const;
  void searchSatisficing(const std::shared_ptr<const GroundTask>& task, SearchLimits& limits, PlannerResult& r,
                         std::vector<int>& plan) const;
  /// Anytime improvement of a found plan within options_.improve_time_s.
  void improve(const std::shared_ptr<const GroundTask>& task, SearchLimits& limits, PlannerResult& r,
               std::vector<int>& plan) const;
  /// True when the optimal search settled the outcome; false (with a warning) when it ran out of
  /// its budget and the satisficing search must answer.
  bool searchOptimal(const std::shared_ptr<const GroundTask>& task, PlannerResult& r) const;

  PlannerOptions options_;
  ProgressCallback progress_;
};

/// The satisficing searches by name, as the command line and the ROS node take them:
/// "[ehc-]gbfs|lama|bfws|lama+bfws" ("ehc-": enforced hill-climbing first), and "ff" for
/// "ehc-gbfs". Sets enforced_hill_climbing and complete_search; false for an unknown name.
bool setSearchByName(const std::string& name, PlannerOptions& options);
/// The names setSearchByName takes, for messages.
extern const char* const kSearchNames;
/// The name of the configuration in `options` ("ehc-lama+bfws").
std::string searchName(const PlannerOptions& options);

/// `plan` without the steps that are not needed (greedy action elimination).
std::vector<int> eliminateRedundantSteps(const GroundTask& task, std::vector<int> plan);

/// The plan in IPC format: one "(action args...)" per line.
std::string formatPlan(const std::vector<PlanStep>& steps);

}  // namespace planner
}  // namespace iropro

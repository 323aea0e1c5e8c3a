#include "iropro/planner/planner.h"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <new>
#include <stdexcept>

#include "iropro/planner/admissible_heuristics.h"
#include "iropro/planner/astar_search.h"
#include "iropro/planner/best_first_width_search.h"
#include "iropro/planner/enforced_hill_climbing.h"
#include "iropro/planner/ff_heuristic.h"
#include "iropro/planner/goal_agenda.h"
#include "iropro/planner/greedy_best_first_search.h"
#include "iropro/planner/interleaved_search.h"
#include "iropro/planner/landmark_count_heuristic.h"
#include "iropro/planner/landmark_graph.h"
#include "iropro/planner/lazy_multi_queue_search.h"
#include "iropro/planner/pddl_parser.h"

namespace iropro {
namespace planner {

const char* outcomeName(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kPlanFound: return "plan found";
    case PlanOutcome::kEmptyPlan: return "empty plan";
    case PlanOutcome::kUnsolvable: return "unsolvable";
    case PlanOutcome::kTimeLimit: return "time limit";
    case PlanOutcome::kMemoryLimit: return "memory limit";
    case PlanOutcome::kParseError: return "parse error";
  }
  return "?";
}

std::string PlanStep::pddl() const {
  std::string s = "(" + action;
  for (const std::string& a : args) s += " " + a;
  return s + ")";
}

std::string formatPlan(const std::vector<PlanStep>& steps) {
  std::string out;
  for (const PlanStep& s : steps) out += s.pddl() + "\n";
  return out;
}

namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
std::string ms(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f ms", seconds * 1000.0);
  return buf;
}
}  // namespace

bool Planner::searchOptimal(const std::shared_ptr<const GroundTask>& task, PlannerResult& r) const {
  const double budget = options_.optimalBudgetSeconds();
  // Half of the memory too: what A* leaves behind must not starve the fallback.
  const std::size_t memory = options_.memory_limit_mb > 0 ? std::max<std::size_t>(1, options_.memory_limit_mb / 2) : 0;
  SearchLimits optimal_limits(budget, memory);
  std::unique_ptr<Heuristic> h;
  if (options_.optimal_heuristic == PlannerOptions::OptimalHeuristic::kHMax) h = std::make_unique<HMaxHeuristic>(*task);
  else h = std::make_unique<LmCutHeuristic>(*task);
  std::string stopped;
  {
    AStarSearch astar(*task, *h, optimal_limits);
    astar.setProgressCallback(progress_);
    try {
      const SearchStatus st = astar.search();
      r.search.add(astar.statistics());
      r.search.initial_h = astar.statistics().initial_h;
      r.solved_by = astar.name();
      if (st == SearchStatus::kSolved) {
        for (int op : astar.plan()) r.steps.push_back(PlanStep{task->operatorName(op), task->operatorArguments(op)});
        r.outcome = PlanOutcome::kPlanFound;
        r.optimal = true;
      } else {
        r.outcome = PlanOutcome::kUnsolvable;
        r.message = "no plan exists: " + astar.name() + " visited all " + std::to_string(r.search.expanded) +
                    " reachable states that are not dead ends";
      }
      return true;
    } catch (const LimitExceeded& e) {
      r.search.add(astar.statistics());
      r.search.initial_h = astar.statistics().initial_h;
      char what[160];
      if (e.kind() == LimitExceeded::kTime) std::snprintf(what, sizeof what, "its time budget of %.3g s", budget);
      else std::snprintf(what, sizeof what, "its memory budget of %zu MB", memory);
      stopped = "no shortest plan proved: " + astar.name() + " used up " + what + " after " +
                std::to_string(astar.statistics().expanded) + " expansions (a shortest plan has at least " +
                std::to_string(astar.lowerBound()) + " steps); the plan comes from the satisficing search " +
                "and may be longer than necessary";
    }
  }
  h.reset();
  malloc_trim(0);  // give A*'s states back before the fallback's memory checks
  r.warnings.push_back(stopped);
  report(stopped);
  return false;
}

const char* const kSearchNames = "ff, gbfs, lama, bfws, lama+bfws, or ehc- before one of the last three";

bool setSearchByName(const std::string& name, PlannerOptions& o) {
  using CS = PlannerOptions::CompleteSearch;
  std::string v = name == "ff" ? "ehc-gbfs" : name;
  const bool ehc = v.rfind("ehc-", 0) == 0;
  if (ehc) v = v.substr(4);
  if (v == "gbfs") o.complete_search = CS::kGreedyFF;
  else if (v == "lama") o.complete_search = CS::kLandmarks;
  else if (v == "bfws") o.complete_search = CS::kWidth;
  else if (v == "lama+bfws") o.complete_search = CS::kLandmarksAndWidth;
  else return false;
  o.enforced_hill_climbing = ehc;
  return true;
}

std::string searchName(const PlannerOptions& o) {
  using CS = PlannerOptions::CompleteSearch;
  const char* complete = o.complete_search == CS::kGreedyFF    ? "gbfs"
                         : o.complete_search == CS::kLandmarks ? "lama"
                         : o.complete_search == CS::kWidth     ? "bfws"
                                                               : "lama+bfws";
  if (o.enforced_hill_climbing && o.complete_search == CS::kGreedyFF) return "ff";
  return std::string(o.enforced_hill_climbing ? "ehc-" : "") + complete;
}

std::vector<int> eliminateRedundantSteps(const GroundTask& task, std::vector<int> plan) {
  // Greedy action elimination: drop step i and every later step that no longer applies; keep the
  // shorter plan when it still reaches the goal. One pass costs |plan|^2 operator applications,
  // so very long plans (Hanoi's thousands of moves, none of them redundant) are left alone.
  if (plan.size() > 1500) return plan;
  const std::vector<StateWord> init = initialState(task);
  std::vector<StateWord> s(init.size()), next(init.size());
  const int words = int(init.size());
  std::vector<int> kept;
  for (size_t i = 0; i < plan.size();) {
    s = init;
    kept.clear();
    for (size_t k = 0; k < plan.size(); ++k) {
      if (k == i || !isApplicable(task, plan[k], s.data())) continue;
      applyOperator(task, plan[k], s.data(), next.data(), words);
      s.swap(next);
      kept.push_back(plan[k]);
    }
    if (satisfiesGoal(task, s.data())) plan.swap(kept);  // step i (and what depended on it) went
    else ++i;
  }
  return plan;
}

void Planner::search(const std::shared_ptr<const GroundTask>& task, SearchLimits& limits, PlannerResult& r) const {
  if (options_.optimal && searchOptimal(task, r)) return;
  std::vector<int> plan;
  searchSatisficing(task, limits, r, plan);
  if (r.outcome != PlanOutcome::kPlanFound) return;
  std::vector<int> shorter = eliminateRedundantSteps(*task, plan);
  if (shorter.size() < plan.size())
    report("plan of " + std::to_string(plan.size()) + " steps shortened to " + std::to_string(shorter.size()) +
           " by leaving out steps that are not needed");
  plan.swap(shorter);
  if (options_.improve_time_s > 0) {
    improve(task, limits, r, plan);
    if (r.optimal && options_.optimal)  // A* gave up, the improvement did not: say it plainly
      for (std::string& w : r.warnings)
        if (w.rfind("no shortest plan proved", 0) == 0)
          w = "the optimal search ran out of its budget; the plan improvement then proved the plan shortest";
  }
  r.steps.clear();
  for (int op : plan) r.steps.push_back(PlanStep{task->operatorName(op), task->operatorArguments(op)});
}

void Planner::improve(const std::shared_ptr<const GroundTask>& task, SearchLimits& limits, PlannerResult& r,
                      std::vector<int>& plan) const {
  // Weighted A* on h_FF with falling weights, each bounded by the best plan so far (only shorter
  // plans count), then A* on LM-cut: its first plan is a shortest one, and running out of states
  // under the bound proves the plan in hand shortest.
  double budget = options_.improve_time_s;
  if (options_.time_limit_s > 0) budget = std::min(budget, options_.time_limit_s - limits.elapsedSeconds());
  if (budget <= 0.001) return;
  const std::size_t before = plan.size();
  SearchLimits improve_limits(
      budget, options_.memory_limit_mb > 0 ? std::max<std::size_t>(1, options_.memory_limit_mb / 2) : 0);
  try {
    for (int weight : {5, 3, 2, 1, 0}) {
      std::unique_ptr<Heuristic> h;
      if (weight > 0) h = std::make_unique<FFHeuristic>(*task);
      else h = std::make_unique<LmCutHeuristic>(*task);
      AStarSearch astar(*task, *h, improve_limits);
      astar.setWeight(std::max(weight, 1));
      astar.setBound(int(plan.size()), weight == 0);
      const SearchStatus st = astar.search();
      if (st == SearchStatus::kSolved) {
        std::vector<int> better = eliminateRedundantSteps(*task, astar.plan());
        report("  " + astar.name() + ": a plan of " + std::to_string(better.size()) + " steps");
        plan.swap(better);
        if (weight == 0) r.optimal = true;
      }
      if (st == SearchStatus::kExhausted) {
        report("  " + astar.name() + ": no plan shorter than " + std::to_string(plan.size()) + " steps exists");
        r.optimal = true;
      }
      if (r.optimal) break;
    }
  } catch (const LimitExceeded&) {
    char what[64];
    std::snprintf(what, sizeof what, "  plan improvement stopped after %g s", budget);
    report(what);
  }
  malloc_trim(0);
  if (plan.size() < before) r.solved_by += ", improved from " + std::to_string(before) + " steps";
}

void Planner::searchSatisficing(const std::shared_ptr<const GroundTask>& task, SearchLimits& limits, PlannerResult& r,
                                std::vector<int>& plan) const {
  FFHeuristic h(*task);
  auto finish = [&](const SearchEngine& engine) {
    r.search.add(engine.statistics());
    if (r.search.initial_h < 0) r.search.initial_h = engine.statistics().initial_h;
  };
  auto adopt = [&](const std::vector<int>& found) {
    plan = found;
    r.outcome = PlanOutcome::kPlanFound;
  };
  if (options_.enforced_hill_climbing) {
    EnforcedHillClimbing ehc(*task, h, limits);
    ehc.setProgressCallback(progress_);
    ehc.setUseAllOperators(!options_.helpful_pruning);
    ehc.setAddedGoalDeletion(options_.added_goal_deletion);
    ehc.setPlateauLimit(options_.plateau_limit);
    if (options_.goal_agenda) {
      GoalAgenda agenda(*task, &limits);
      if (agenda.groups().size() > 1) {
        report("goal agenda: " + std::to_string(agenda.groups().size()) + " stages from " +
               std::to_string(agenda.orderings()) + " goal orderings" +
               (agenda.usedMutexes() ? " (h^2 mutexes)" : " (estimated)"));
        ehc.setGoalAgenda(agenda.groups());
      }
    }
    SearchStatus st;
    try {
      st = ehc.search();
    } catch (...) {
      finish(ehc);
      throw;
    }
    finish(ehc);
    if (st == SearchStatus::kSolved) {
      adopt(ehc.plan());
      r.solved_by = ehc.name();
      return;
    }
    if (!options_.best_first_fallback) {
      r.outcome = PlanOutcome::kUnsolvable;
      r.solved_by = ehc.name();
      r.message = "enforced hill-climbing gave up and the complete search is switched off: no plan found";
      return;
    }
    report("switching to the complete search");
  }
  using CS = PlannerOptions::CompleteSearch;
  const CS kind = options_.complete_search;
  std::unique_ptr<SearchEngine> complete;
  std::unique_ptr<LazyMultiQueueSearch> lazy;
  std::unique_ptr<BestFirstWidthSearch> width;
  std::shared_ptr<LandmarkGraph> landmarks;
  std::unique_ptr<LandmarkCountHeuristic> lm_count;
  std::unique_ptr<FFHeuristic> width_h;
  std::unique_ptr<LandmarkCountHeuristic> width_lm;
  const bool width_on = kind == CS::kWidth || kind == CS::kLandmarksAndWidth;
  const bool in_portfolio = kind == CS::kLandmarksAndWidth;
  const int width_prune = options_.width_prune_above >= 0 ? options_.width_prune_above : (in_portfolio ? 2 : 0);
  const bool width_landmarks = options_.width_landmarks >= 0 ? options_.width_landmarks > 0 : in_portfolio;
  if (kind == CS::kLandmarks || in_portfolio || (width_on && width_landmarks)) {
    landmarks = std::make_shared<LandmarkGraph>(*task, &limits);
    report("landmarks: " + std::to_string(landmarks->size()) + " facts, " + std::to_string(landmarks->orderings()) +
           " orderings");
  }
  if (kind == CS::kLandmarks || kind == CS::kLandmarksAndWidth) {
    lm_count = std::make_unique<LandmarkCountHeuristic>(*task, landmarks);
    lazy = std::make_unique<LazyMultiQueueSearch>(*task, std::vector<Heuristic*>{&h, lm_count.get()}, limits);
    lazy->setProgressCallback(progress_);
  }
  if (width_on) {
    width_h = std::make_unique<FFHeuristic>(*task);  // its own: the lazy search reads h's helpful operators
    width = std::make_unique<BestFirstWidthSearch>(*task, *width_h, limits);
    width->setProgressCallback(progress_);
    width->setPruneAbove(width_prune);
    width->setCheckDeadEnds(options_.width_dead_ends);
    if (width_landmarks) {
      width_lm = std::make_unique<LandmarkCountHeuristic>(*task, landmarks);
      width_lm->setComputePreferred(false);
      width->setProgressMeasure(width_lm.get());
    }
  }
  if (kind == CS::kLandmarksAndWidth) {
    auto portfolio = std::make_unique<InterleavedSearch>(*task, h, limits);
    portfolio->add(lazy.get(), 1.0);
    portfolio->add(width.get(), options_.width_share);
    complete = std::move(portfolio);
  } else if (kind == CS::kLandmarks) {
    complete = std::move(lazy);
  } else if (kind == CS::kWidth) {
    complete = std::move(width);
  } else {
    complete = std::make_unique<GreedyBestFirstSearch>(*task, h, limits);
  }
  complete->setProgressCallback(progress_);
  SearchStatus st;
  try {
    st = complete->search();
  } catch (...) {
    finish(*complete);
    throw;
  }
  finish(*complete);
  r.solved_by = complete->name();
  if (auto* portfolio = dynamic_cast<const InterleavedSearch*>(complete.get()); portfolio && portfolio->winner())
    r.solved_by = portfolio->winner()->name() + " (in turns with " +
                  (portfolio->winner() == lazy.get() ? width->name() : lazy->name()) + ")";
  if (st == SearchStatus::kSolved) {
    adopt(complete->plan());
    return;
  }
  r.outcome = PlanOutcome::kUnsolvable;
  if (st == SearchStatus::kFailed) {  // only a pruning width search alone gives up
    r.message = complete->name() + " gave up (it drops states that are not novel): no plan found";
    return;
  }
  r.message = "no plan exists: the complete search visited all " + std::to_string(r.search.expanded) +
              " reachable states that are not dead ends";
}

PlannerResult Planner::solve(std::string_view domain_text, const std::string& domain_source,
                             std::string_view problem_text, const std::string& problem_source) const {
  const auto t0 = std::chrono::steady_clock::now();
  SearchLimits limits(options_.time_limit_s, options_.memory_limit_mb);
  PlannerResult r;
  std::shared_ptr<const GroundTask> task;
  auto stage = "parsing";
  try {
    std::shared_ptr<LiftedTask> lifted;
    try {
      lifted = std::make_shared<LiftedTask>(parseTask(domain_text, domain_source, problem_text, problem_source));
    } catch (const ParseError& e) {
      r.outcome = PlanOutcome::kParseError;
      r.message = e.what();
      r.seconds = since(t0);
      report(r.message);
      return r;
    }
    r.warnings = lifted->warnings;
    r.parse_seconds = since(t0);
    report("parsed domain " + lifted->domain->name + " and problem " + lifted->problem_name + " in " +
           ms(r.parse_seconds) + ": " + std::to_string(lifted->domain->actions.size()) + " actions, " +
           std::to_string(lifted->objects.size()) + " objects, " + std::to_string(lifted->init.size()) +
           " initial facts, " + std::to_string(lifted->goal.size()) + " goal literals");
    for (const std::string& w : r.warnings) report(w);

    stage = "grounding";
    const auto tg = std::chrono::steady_clock::now();
    Grounder grounder(lifted);
    grounder.setLimits(&limits);
    GroundingResult g = grounder.ground();
    r.ground_seconds = since(tg);
    r.grounding = g.stats;
    r.unreachable_goals = g.unreachable_goals;
    r.impossible_actions = g.impossible_actions;
    report("grounded in " + ms(r.ground_seconds) + ": " + std::to_string(g.stats.reachable_operators) +
           " reachable actions, " + std::to_string(g.stats.static_predicates) + " static predicates; " +
           std::to_string(g.stats.facts) + " facts and " + std::to_string(g.stats.operators) +
           " operators relevant to the goal");
    for (const std::string& a : r.impossible_actions) report("never applicable: " + a);
    if (!g.task) {
      r.outcome = PlanOutcome::kUnsolvable;
      r.solved_by = "relaxed reachability";
      r.message = "no plan exists: " + std::to_string(r.unreachable_goals.size()) + " goal fact" +
                  (r.unreachable_goals.size() == 1 ? " is" : "s are") +
                  " unreachable even when delete effects are ignored";
      for (const std::string& u : r.unreachable_goals) report("unreachable goal: " + u);
      report(r.message);
      r.seconds = since(t0);
      return r;
    }
    task = g.task;
    std::vector<StateWord> init = initialState(*task);
    if (satisfiesGoal(*task, init.data())) {
      r.outcome = PlanOutcome::kEmptyPlan;
      r.solved_by = "initial state";
      r.optimal = true;
      r.message = "the goal already holds in the initial state: the plan is empty";
      r.impossible_actions.clear();
      report(r.message);
      r.seconds = since(t0);
      return r;
    }
    stage = "search";
    const auto ts = std::chrono::steady_clock::now();
    try {
      search(task, limits, r);
    } catch (...) {
      r.search_seconds = since(ts);
      throw;
    }
    r.search_seconds = since(ts);
    if (r.outcome == PlanOutcome::kPlanFound) {
      r.impossible_actions.clear();
      r.message = "plan found: " + std::to_string(r.steps.size()) + " steps by " + r.solved_by +
                  (r.optimal ? " (proved shortest)" : "");
    }
  } catch (const LimitExceeded& e) {
    r.outcome = e.kind() == LimitExceeded::kTime ? PlanOutcome::kTimeLimit : PlanOutcome::kMemoryLimit;
    r.steps.clear();
    char limit[64];
    if (e.kind() == LimitExceeded::kTime)
      std::snprintf(limit, sizeof limit, "time limit of %g s", options_.time_limit_s);
    else std::snprintf(limit, sizeof limit, "memory limit of %zu MB", options_.memory_limit_mb);
    r.message = std::string(limit) + " reached during " + stage;
  } catch (const std::bad_alloc&) {
    r.outcome = PlanOutcome::kMemoryLimit;
    r.steps.clear();
    r.message = std::string("out of memory during ") + stage;
  } catch (const std::length_error&) {
    // A container asked for more elements than it can hold: the task is too big to represent.
    r.outcome = PlanOutcome::kMemoryLimit;
    r.steps.clear();
    r.message = std::string("the task is too large to represent (during ") + stage + ")";
  }
  r.seconds = since(t0);
  report(r.message);
  return r;
}

}  // namespace planner
}  // namespace iropro

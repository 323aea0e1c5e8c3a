// The optimal mode: A* with an admissible heuristic must find plans exactly as short as a
// brute-force breadth-first search does, on the thesis tasks, on generated tabletop tasks of the
// kind the core writes (up to 6 objects on 4 positions) and on small IPC tasks; both heuristics
// must never estimate above the true distance; the same task text must give the same plan; and a
// budget too small for A* must end in the satisficing plan, marked not optimal, with a warning.
#include <gtest/gtest.h>

#include <cstdio>
#include <deque>

#include "iropro/planner/admissible_heuristics.h"
#include "iropro/planner/astar_search.h"
#include "iropro/planner/grounder.h"
#include "iropro/planner/successor_generator.h"
#include "tabletop_tasks.h"
#include "test_util.h"

using namespace iropro::planner;
using iropro::planner::testing::dataPath;
using iropro::planner::testing::Grounded;
using iropro::planner::testing::groundTexts;
using iropro::planner::testing::PlanValidator;
using iropro::planner::testing::readFile;
using iropro::planner::testing::solveChecked;
using iropro::planner::testing::TabletopSpec;
using iropro::planner::testing::TabletopTask;

namespace {

/// Length of a shortest plan from `start` by breadth-first search over every state (-1: none),
/// and the states of one shortest plan (start first) in `path`. No heuristic, no pruning.
int breadthFirstDistance(const GroundTask& task, const std::vector<StateWord>& start,
                         std::vector<std::vector<StateWord>>* path = nullptr) {
  StateRegistry reg(task.numFacts());
  SuccessorGenerator succ(task);
  std::vector<uint32_t> parent{0};
  std::vector<int> depth{0};
  reg.insert(start.data());
  std::deque<uint32_t> queue{0};
  std::vector<int> ops;
  std::vector<StateWord> next(start.size());
  while (!queue.empty()) {
    const uint32_t id = queue.front();
    queue.pop_front();
    if (satisfiesGoal(task, reg.get(id))) {
      if (path) {
        path->clear();
        for (uint32_t n = id;; n = parent[n]) {
          path->emplace_back(reg.get(n), reg.get(n) + reg.words());
          if (n == 0) break;
        }
        std::reverse(path->begin(), path->end());
      }
      return depth[id];
    }
    succ.applicableOperators(reg.get(id), ops);
    for (int op : ops) {
      applyOperator(task, op, reg.get(id), next.data(), reg.words());
      auto [nid, fresh] = reg.insert(next.data());
      if (!fresh) continue;
      parent.push_back(id);
      depth.push_back(depth[id] + 1);
      queue.push_back(nid);
    }
  }
  return -1;
}

std::vector<PlanStep> steps(const GroundTask& t, const std::vector<int>& plan) {
  std::vector<PlanStep> out;
  for (int op : plan) out.push_back(PlanStep{t.operatorName(op), t.operatorArguments(op)});
  return out;
}

PlannerOptions optimalOptions(double optimal_time = 0) {
  PlannerOptions opt;
  opt.time_limit_s = 60;
  opt.optimal = true;
  opt.optimal_time_limit_s = optimal_time;
  return opt;
}

/// A* (both heuristics) and the Planner's optimal mode against breadth-first search on one task;
/// every state of a shortest plan also checks that neither heuristic overestimates. Returns the
/// length of a shortest plan, -1 when there is none (then the optimal mode must prove that).
int expectOptimal(const std::string& domain, const std::string& problem, const std::string& what) {
  SCOPED_TRACE(what);
  Grounded g = groundTexts(domain, problem);
  std::vector<std::vector<StateWord>> path;
  const int shortest = g.task ? breadthFirstDistance(*g.task, initialState(*g.task), &path) : -1;
  PlannerResult r = solveChecked(domain, problem, optimalOptions());
  if (shortest < 0) {
    EXPECT_EQ(r.outcome, PlanOutcome::kUnsolvable) << r.message;
    EXPECT_FALSE(r.optimal);
    return -1;
  }
  const PlanOutcome expected = shortest == 0 ? PlanOutcome::kEmptyPlan : PlanOutcome::kPlanFound;
  EXPECT_EQ(r.outcome, expected) << r.message;
  if (r.outcome != expected) return shortest;
  EXPECT_EQ(int(r.steps.size()), shortest);
  EXPECT_TRUE(r.optimal);
  if (shortest > 0) {
    EXPECT_EQ(r.solved_by, "A* with LM-cut");
    EXPECT_NE(r.message.find("(proved shortest)"), std::string::npos) << r.message;
  }

  LmCutHeuristic lmcut(*g.task);
  HMaxHeuristic hmax(*g.task);
  for (size_t i = 0; i < path.size(); ++i) {
    const int remaining = shortest - int(i);
    const int hm = hmax.evaluate(path[i].data());
    const int lc = lmcut.evaluate(path[i].data());
    EXPECT_LE(hm, lc) << "LM-cut below h_max at step " << i;
    EXPECT_LE(lc, remaining) << "LM-cut overestimates at step " << i;
  }
  for (Heuristic* h : std::initializer_list<Heuristic*>{&lmcut, &hmax}) {
    SearchLimits limits(60);
    AStarSearch astar(*g.task, *h, limits);
    EXPECT_EQ(astar.search(), SearchStatus::kSolved) << h->name();
    EXPECT_EQ(int(astar.plan().size()), shortest) << h->name();
    auto v = PlanValidator(*g.lifted).validate(steps(*g.task, astar.plan()));
    EXPECT_TRUE(v.valid) << h->name() << ": " << v.error;
  }
  return shortest;
}

const char* kCorridor = R"((define (domain corridor) (:requirements :strips)
  (:predicates (at ?l) (next ?a ?b) (visited ?l))
  (:action walk :parameters (?a ?b) :precondition (and (at ?a) (next ?a ?b))
    :effect (and (at ?b) (visited ?b) (not (at ?a))))))";

const char* kDoors = R"((define (domain doors) (:requirements :strips)
  (:predicates (key) (door ?d) (open ?d) (light ?l) (on ?l))
  (:action unlock :parameters (?d) :precondition (and (key) (door ?d)) :effect (and (open ?d) (not (key))))
  (:action switch-on :parameters (?l) :precondition (light ?l) :effect (on ?l))
  (:action switch-off :parameters (?l) :precondition (on ?l) :effect (not (on ?l)))))";

std::string lightsAndDoors(int n, bool second_door) {
  std::string p = "(define (problem ld) (:domain doors) (:objects";
  for (int i = 0; i < n; ++i) p += " l" + std::to_string(i);
  p += " d1 d2) (:init (key) (door d1) (door d2)";
  for (int i = 0; i < n; ++i) p += " (light l" + std::to_string(i) + ")";
  p += ") (:goal (and (open d1)";
  if (second_door) p += " (open d2)";
  for (int i = 0; i < n; ++i) p += " (on l" + std::to_string(i) + ")";
  return p + ")))";
}

/// Gripper with n balls in room a, all to room b: trivial for the satisficing search, and A*
/// with LM-cut drowns in the symmetric orderings long before n = 40.
std::string gripper(int n) {
  std::string p = "(define (problem g) (:domain gripper-strips) (:objects rooma roomb left right";
  for (int i = 1; i <= n; ++i) p += " ball" + std::to_string(i);
  p += ") (:init (room rooma) (room roomb) (gripper left) (gripper right) (at-robby rooma) (free left) (free right)";
  for (int i = 1; i <= n; ++i) p += " (ball ball" + std::to_string(i) + ") (at ball" + std::to_string(i) + " rooma)";
  p += ") (:goal (and";
  for (int i = 1; i <= n; ++i) p += " (at ball" + std::to_string(i) + " roomb)";
  return p + ")))";
}

}  // namespace

TEST(AdmissibleHeuristics, ValuesCheckedByHand) {
  // Corridor l0 - l1 - l2 - l3: three walks, and both heuristics see all three.
  const std::string corridor =
      "(define (problem c) (:domain corridor) (:objects l0 l1 l2 l3) (:init (at l0) "
      "(next l0 l1) (next l1 l0) (next l1 l2) (next l2 l1) (next l2 l3) (next l3 l2)) "
      "(:goal (and (at l3))))";
  Grounded c = groundTexts(kCorridor, corridor);
  std::vector<StateWord> s = initialState(*c.task);
  EXPECT_EQ(HMaxHeuristic(*c.task).evaluate(s.data()), 3);
  EXPECT_EQ(LmCutHeuristic(*c.task).evaluate(s.data()), 3);

  // Both doors and n lights: every one is a separate landmark of cost 1 for LM-cut (n + 2),
  // while h_max only sees the most expensive single goal (1).
  Grounded d = groundTexts(kDoors, lightsAndDoors(5, true));
  s = initialState(*d.task);
  LmCutHeuristic lmcut(*d.task);
  EXPECT_EQ(HMaxHeuristic(*d.task).evaluate(s.data()), 1);
  EXPECT_EQ(lmcut.evaluate(s.data()), 7);
  EXPECT_EQ(lmcut.cutsFound(), 7);

  // No key and a closed door: a dead end for both.
  std::vector<StateWord> nothing(s.size(), 0);
  EXPECT_EQ(HMaxHeuristic(*d.task).evaluate(nothing.data()), Heuristic::kDeadEnd);
  EXPECT_EQ(lmcut.evaluate(nothing.data()), Heuristic::kDeadEnd);
}

TEST(OptimalSearch, MatchesBreadthFirstOnTheThesisTasks) {
  const std::string domain = readFile(dataPath("thesis/domain.pddl"));
  for (const char* p : {"swap", "blocks-world-task34", "house"})
    EXPECT_GE(expectOptimal(domain, readFile(dataPath(std::string("thesis/") + p + ".pddl")), p), 1);
  // Task 2 with the two stackable facts its tower needs (as printed it is relaxed-unsolvable).
  std::string fixed = readFile(dataPath("thesis/blocks-world-task2.pddl"));
  fixed.replace(fixed.find("(flat posA)"), 0, "(stackable obj4 obj3) (stackable obj2 obj4) ");
  EXPECT_GE(expectOptimal(domain, fixed, "blocks-world-task2 with its stackable facts"), 1);
}

TEST(OptimalSearch, MatchesBreadthFirstOnGeneratedTabletopTasks) {
  // 2 to 6 objects on the thesis's four positions (and three), by the workcell's stacking rules
  // and with towers of cubes; 42 tasks in all, each with its own seed. A few of them have no plan
  // (every position taken and nothing may go where it must): the optimal mode must prove that.
  const std::string domain = readFile(dataPath("thesis/domain.pddl"));
  int tasks = 0, solvable = 0, longest = 0;
  for (int objects = 2; objects <= 6; ++objects)
    for (int positions : {3, 4})
      for (bool towers : {false, true})
        for (uint32_t seed = 1; seed <= (objects >= 5 ? 1u : 2u) + (positions == 4 ? 1u : 0u); ++seed) {
          TabletopSpec spec;
          spec.objects = objects;
          spec.positions = positions;
          spec.cubes_on_cubes = towers;
          spec.seed = seed * 1000u + uint32_t(objects * 10 + positions) + (towers ? 7u : 0u);
          const std::string problem = TabletopTask(spec).problem();
          const int shortest = expectOptimal(domain, problem,
                                             std::to_string(objects) + " objects, " + std::to_string(positions) +
                                                 " positions" + (towers ? ", cubes on cubes" : "") + ", seed " +
                                                 std::to_string(spec.seed) + ":\n" + problem);
          longest = std::max(longest, shortest);
          solvable += shortest >= 0 ? 1 : 0;
          ++tasks;
        }
  EXPECT_EQ(tasks, 42);
  std::printf("%d tabletop tasks, %d solvable, longest shortest plan %d steps\n", tasks, solvable, longest);
  EXPECT_GE(solvable, 36);
  EXPECT_GE(longest, 5);  // the set is not all one-step tasks
}

TEST(OptimalSearch, MatchesBreadthFirstOnSmallIpcTasks) {
  for (auto [d, p] : {std::pair<const char*, const char*>{"blocks/domain.pddl", "blocks/probBLOCKS-4-0.pddl"},
                      {"blocks/domain.pddl", "blocks/probBLOCKS-6-0.pddl"},
                      {"gripper/domain.pddl", "gripper/prob01.pddl"},
                      {"hanoi/domain.pddl", "hanoi/pfile1.pddl"},
                      {"logistics00/domain.pddl", "logistics00/probLOGISTICS-4-0.pddl"},
                      {"miconic/domain.pddl", "miconic/s1-0.pddl"}})
    EXPECT_GE(
        expectOptimal(readFile(dataPath(std::string("ipc/") + d)), readFile(dataPath(std::string("ipc/") + p)), p), 1);
}

TEST(OptimalSearch, SameTaskTextSamePlan) {
  // Many shortest plans exist here (any order of the lights); the choice must not vary.
  const std::string problem = lightsAndDoors(6, false);
  PlannerResult a = solveChecked(kDoors, problem, optimalOptions());
  ASSERT_EQ(a.outcome, PlanOutcome::kPlanFound) << a.message;
  EXPECT_EQ(a.steps.size(), 7u);
  for (int run = 0; run < 3; ++run) {
    PlannerResult b = solveChecked(kDoors, problem, optimalOptions());
    EXPECT_EQ(formatPlan(b.steps), formatPlan(a.steps));
  }
  TabletopSpec spec;
  spec.objects = 6;
  spec.cubes_on_cubes = true;
  spec.seed = 77;
  const std::string domain = readFile(dataPath("thesis/domain.pddl"));
  const std::string tabletop = TabletopTask(spec).problem();
  PlannerResult t1 = solveChecked(domain, tabletop, optimalOptions());
  PlannerResult t2 = solveChecked(domain, tabletop, optimalOptions());
  EXPECT_TRUE(t1.optimal);
  EXPECT_EQ(formatPlan(t1.steps), formatPlan(t2.steps));
}

TEST(OptimalSearch, ProvesUnsolvableByExhaustion) {
  PlannerResult r = solveChecked(kDoors, lightsAndDoors(3, true), optimalOptions());
  EXPECT_EQ(r.outcome, PlanOutcome::kUnsolvable) << r.message;
  EXPECT_EQ(r.solved_by, "A* with LM-cut");
  EXPECT_FALSE(r.optimal);
  EXPECT_NE(r.message.find("no plan exists"), std::string::npos);
}

TEST(OptimalSearch, FallsBackToTheSatisficingSearchWhenItsBudgetRunsOut) {
  const std::string domain = readFile(dataPath("ipc/gripper/domain.pddl"));
  PlannerResult r = solveChecked(domain, gripper(40), optimalOptions(0.05));
  ASSERT_EQ(r.outcome, PlanOutcome::kPlanFound) << r.message;
  EXPECT_FALSE(r.optimal);
  EXPECT_NE(r.solved_by.find("hill-climbing"), std::string::npos) << r.solved_by;
  EXPECT_EQ(r.message.find("(proved shortest)"), std::string::npos);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].rfind("no shortest plan proved: A* with LM-cut used up its time budget of 0.05 s", 0), 0u)
      << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("may be longer than necessary"), std::string::npos);
}

TEST(OptimalSearch, BudgetIsAtMostHalfOfTheTimeLimit) {
  // The split itself, without running a search: a run against the wall clock would measure
  // the machine's load as much as the planner (the fallback's share was once too short at a
  // load of 20). The run above shows the budget is applied and the fallback answers.
  PlannerOptions opt = optimalOptions(0);
  opt.time_limit_s = 2.0;
  EXPECT_DOUBLE_EQ(opt.optimalBudgetSeconds(), 1.0);  // no budget of its own: half the limit
  opt.optimal_time_limit_s = 30;
  EXPECT_DOUBLE_EQ(opt.optimalBudgetSeconds(), 1.0);  // larger than half: cut down to it
  opt.optimal_time_limit_s = 0.25;
  EXPECT_DOUBLE_EQ(opt.optimalBudgetSeconds(), 0.25);  // within half: kept
  opt.time_limit_s = 0;
  EXPECT_DOUBLE_EQ(opt.optimalBudgetSeconds(), 0.25);  // no time limit: its own budget
  opt.optimal_time_limit_s = 0;
  EXPECT_LE(opt.optimalBudgetSeconds(), 0.0);  // neither: the optimal search runs unbounded
}

TEST(OptimalSearch, EmptyPlanIsOptimalAndSatisficingPlansAreNot) {
  const std::string done =
      "(define (problem c) (:domain corridor) (:objects l0 l1) (:init (at l0) (next l0 l1)) "
      "(:goal (and (at l0))))";
  PlannerResult r = solveChecked(kCorridor, done, optimalOptions());
  EXPECT_EQ(r.outcome, PlanOutcome::kEmptyPlan);
  EXPECT_TRUE(r.optimal);
  r = solveChecked(readFile(dataPath("thesis/domain.pddl")), readFile(dataPath("thesis/swap.pddl")));
  EXPECT_EQ(r.outcome, PlanOutcome::kPlanFound);
  EXPECT_FALSE(r.optimal);  // not asked for: the satisficing search does not claim it
}

TEST(PlanImprovement, RedundantStepsAreLeftOut) {
  // There and back again before walking on: the detour goes, the rest stays.
  const std::string corridor =
      "(define (problem c) (:domain corridor) (:objects l0 l1 l2) (:init (at l0) "
      "(next l0 l1) (next l1 l0) (next l1 l2)) (:goal (and (at l2))))";
  Grounded g = groundTexts(kCorridor, corridor);
  auto op = [&](const std::string& text) {
    for (int o = 0; o < g.task->numOperators(); ++o)
      if (g.task->operatorText(o) == text) return o;
    return -1;
  };
  const std::vector<int> detour{op("(walk l0 l1)"), op("(walk l1 l0)"), op("(walk l0 l1)"), op("(walk l1 l2)")};
  const std::vector<int> shorter = eliminateRedundantSteps(*g.task, detour);
  EXPECT_EQ(steps(*g.task, shorter).size(), 2u);
  EXPECT_EQ(g.task->operatorText(shorter[0]), "(walk l0 l1)");
  EXPECT_EQ(g.task->operatorText(shorter[1]), "(walk l1 l2)");
  // Nothing to leave out of a shortest plan.
  EXPECT_EQ(eliminateRedundantSteps(*g.task, shorter), shorter);
}

TEST(PlanImprovement, ImprovedPlansOfGeneratedTabletopTasksAreProvedShortest) {
  // With time to spare, the improvement ends by proving the plan shortest: the satisficing plan
  // shrinks to the breadth-first length and is marked optimal.
  const std::string domain = readFile(dataPath("thesis/domain.pddl"));
  for (int objects : {4, 5, 6})
    for (uint32_t seed : {11u, 12u, 13u}) {
      TabletopSpec spec;
      spec.objects = objects;
      spec.positions = 4;
      spec.cubes_on_cubes = true;
      spec.seed = seed * 100u + uint32_t(objects);
      const std::string problem = TabletopTask(spec).problem();
      SCOPED_TRACE(problem);
      Grounded g = groundTexts(domain, problem);
      ASSERT_TRUE(g.task);
      const int shortest = breadthFirstDistance(*g.task, initialState(*g.task));
      PlannerOptions plain;
      PlannerResult first = solveChecked(domain, problem, plain);
      PlannerOptions opt;
      opt.improve_time_s = 60;  // ends early, when the plan is proved shortest
      PlannerResult r = solveChecked(domain, problem, opt);
      if (shortest == 0) continue;
      ASSERT_EQ(r.outcome, PlanOutcome::kPlanFound) << r.message;
      EXPECT_TRUE(r.optimal) << r.message;
      EXPECT_EQ(int(r.steps.size()), shortest);
      EXPECT_LE(r.steps.size(), first.steps.size());
      EXPECT_FALSE(first.optimal);
    }
  // Blocks with six blocks: FF's strategy finds 18 steps, the shortest plan has 12.
  const std::string bd = readFile(dataPath("ipc/blocks/domain.pddl")),
                    bp = readFile(dataPath("ipc/blocks/probBLOCKS-6-0.pddl"));
  Grounded g = groundTexts(bd, bp);
  const int shortest = breadthFirstDistance(*g.task, initialState(*g.task));
  PlannerResult first = solveChecked(bd, bp);
  PlannerOptions opt;
  opt.improve_time_s = 60;
  PlannerResult r = solveChecked(bd, bp, opt);
  EXPECT_GT(int(first.steps.size()), shortest);
  EXPECT_EQ(int(r.steps.size()), shortest);
  EXPECT_TRUE(r.optimal);
  EXPECT_NE(r.message.find("improved from"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("(proved shortest)"), std::string::npos) << r.message;
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

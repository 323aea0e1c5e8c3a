// Search: the heuristic on states checked by hand, the goal agenda, both search algorithms on
// their own, and every outcome of the Planner (plan, empty plan, unsolvable two ways, time limit,
// memory limit). Every plan returned is checked by the independent validator.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "iropro/planner/enforced_hill_climbing.h"
#include "iropro/planner/ff_heuristic.h"
#include "iropro/planner/goal_agenda.h"
#include "iropro/planner/greedy_best_first_search.h"
#include "iropro/planner/grounder.h"
#include "iropro/planner/pair_reachability.h"
#include "test_util.h"

using namespace iropro::planner;
using iropro::planner::testing::dataPath;
using iropro::planner::testing::Grounded;
using iropro::planner::testing::groundTexts;
using iropro::planner::testing::PlanValidator;
using iropro::planner::testing::readFile;
using iropro::planner::testing::solveChecked;
using iropro::planner::testing::solveFiles;

namespace {

Grounded groundFiles(const std::string& d, const std::string& p) {
  return groundTexts(readFile(dataPath(d)), readFile(dataPath(p)));
}

std::vector<PlanStep> steps(const GroundTask& t, const std::vector<int>& plan) {
  std::vector<PlanStep> out;
  for (int op : plan) out.push_back(PlanStep{t.operatorName(op), t.operatorArguments(op)});
  return out;
}

int factId(const GroundTask& t, const std::string& text) {
  for (int f = 0; f < t.numFacts(); ++f)
    if (t.factText(f) == text) return f;
  return -1;
}

// A corridor l0 - l1 - l2 - l3 the robot walks, visiting places.
const char* kCorridor = R"((define (domain corridor) (:requirements :strips)
  (:predicates (at ?l) (next ?a ?b) (visited ?l))
  (:action walk :parameters (?a ?b) :precondition (and (at ?a) (next ?a ?b))
    :effect (and (at ?b) (visited ?b) (not (at ?a))))))";

std::string corridorProblem(const std::string& start, const std::string& goal) {
  return "(define (problem c) (:domain corridor) (:objects l0 l1 l2 l3) (:init (at " + start +
         ") (next l0 l1) (next l1 l0) (next l1 l2) (next l2 l1) (next l2 l3) (next l3 l2)) (:goal (and " + goal + ")))";
}

// n lights to switch on, and two doors but only one key: relaxed, both doors open; really, the
// second door never does. Unsolvable, with 2^n states to visit before that is certain.
std::string lightsAndDoors(int n) {
  std::string p = "(define (problem ld) (:domain doors) (:objects";
  for (int i = 0; i < n; ++i) p += " l" + std::to_string(i);
  p += " d1 d2) (:init (key) (door d1) (door d2)";
  for (int i = 0; i < n; ++i) p += " (light l" + std::to_string(i) + ")";
  p += ") (:goal (and (open d1) (open d2)";
  for (int i = 0; i < n; ++i) p += " (on l" + std::to_string(i) + ")";
  return p + ")))";
}
const char* kDoors = R"((define (domain doors) (:requirements :strips)
  (:predicates (key) (door ?d) (open ?d) (light ?l) (on ?l))
  (:action unlock :parameters (?d) :precondition (and (key) (door ?d)) :effect (and (open ?d) (not (key))))
  (:action switch-on :parameters (?l) :precondition (light ?l) :effect (on ?l))
  (:action switch-off :parameters (?l) :precondition (on ?l) :effect (not (on ?l)))))";

std::string hanoi(int discs) {
  // Pegs p1..p3, discs d1 (smallest) .. dn on p1; all to p3. (smaller x y): x is smaller than y.
  std::string p = "(define (problem h) (:domain hanoi) (:objects p1 p2 p3";
  for (int i = 1; i <= discs; ++i) p += " d" + std::to_string(i);
  p += ") (:init";
  for (int i = 1; i <= discs; ++i)
    for (const char* peg : {"p1", "p2", "p3"}) p += " (smaller " + std::string(peg) + " d" + std::to_string(i) + ")";
  for (int i = 1; i <= discs; ++i)
    for (int j = i + 1; j <= discs; ++j) p += " (smaller d" + std::to_string(j) + " d" + std::to_string(i) + ")";
  p += " (clear p2) (clear p3) (clear d1)";
  for (int i = 1; i < discs; ++i) p += " (on d" + std::to_string(i) + " d" + std::to_string(i + 1) + ")";
  p += " (on d" + std::to_string(discs) + " p1)) (:goal (and";
  for (int i = 1; i < discs; ++i) p += " (on d" + std::to_string(i) + " d" + std::to_string(i + 1) + ")";
  return p + " (on d" + std::to_string(discs) + " p3))))";
}

}  // namespace

TEST(FFHeuristic, DistancesAndHelpfulOperatorsOnACorridor) {
  Grounded g = groundTexts(kCorridor, corridorProblem("l0", "(at l3)"));
  ASSERT_TRUE(g.task);
  FFHeuristic h(*g.task);
  std::vector<StateWord> s = initialState(*g.task);
  EXPECT_EQ(h.evaluate(s.data()), 3);
  ASSERT_EQ(h.helpfulOperators().size(), 1u);
  EXPECT_EQ(g.task->operatorText(h.helpfulOperators()[0]), "(walk l0 l1)");
  EXPECT_EQ(h.relaxedPlan().size(), 3u);

  // From l1, visiting both ends: the relaxed plan walks both ways at once, h = 2, both helpful.
  Grounded two = groundTexts(kCorridor, corridorProblem("l1", "(visited l0) (visited l2)"));
  FFHeuristic h2(*two.task);
  s = initialState(*two.task);
  EXPECT_EQ(h2.evaluate(s.data()), 2);
  std::vector<std::string> helpful;
  for (int o : h2.helpfulOperators()) helpful.push_back(two.task->operatorText(o));
  std::sort(helpful.begin(), helpful.end());
  EXPECT_EQ(helpful, (std::vector<std::string>{"(walk l1 l0)", "(walk l1 l2)"}));

  // The goal state is 0; a state from which the goal is unreachable is a dead end.
  Grounded gg = groundTexts(kCorridor, corridorProblem("l0", "(at l3)"));
  FFHeuristic h3(*gg.task);
  std::vector<StateWord> at3(initialState(*gg.task).size(), 0);
  setFact(at3.data(), factId(*gg.task, "(at l3)"));
  EXPECT_EQ(h3.evaluate(at3.data()), 0);
  std::vector<StateWord> nowhere(at3.size(), 0);
  EXPECT_EQ(h3.evaluate(nowhere.data()), Heuristic::kDeadEnd);
}

TEST(FFHeuristic, RelaxedPlanIsARealRelaxedPlan) {
  // On the thesis swap, operators of one layer may not supply each other's preconditions: the
  // relaxed plan must be executable layer by layer with deletes ignored.
  Grounded g = groundFiles("thesis/domain.pddl", "thesis/swap.pddl");
  FFHeuristic h(*g.task);
  std::vector<StateWord> s = initialState(*g.task);
  const int value = h.evaluate(s.data());
  EXPECT_GE(value, 3);  // the shortest relaxed plan has 3 steps
  std::vector<char> have(g.task->numFacts(), 0);
  for (int f : g.task->initialFacts()) have[f] = 1;
  std::vector<int> todo = h.relaxedPlan();
  for (bool progress = true; progress && !todo.empty();) {
    progress = false;
    std::vector<int> later;
    std::vector<int> ready;
    for (int o : todo) {
      bool ok = true;
      for (int p : g.task->preconditions(o)) ok = ok && have[p];
      (ok ? ready : later).push_back(o);
    }
    for (int o : ready)
      for (int a : g.task->adds(o)) have[a] = 1;
    progress = !ready.empty();
    todo = later;
  }
  EXPECT_TRUE(todo.empty());
  for (int f : g.task->goalFacts()) EXPECT_TRUE(have[f]);
}

TEST(PairReachability, FindsBlocksWorldMutexes) {
  Grounded g = groundFiles("ipc/blocks/domain.pddl", "ipc/blocks/probBLOCKS-4-0.pddl");
  PairReachability pairs(*g.task);
  const int ha = factId(*g.task, "(holding A)"), hb = factId(*g.task, "(holding B)");
  const int ta = factId(*g.task, "(ontable A)"), ca = factId(*g.task, "(clear A)");
  ASSERT_GE(ha, 0);
  ASSERT_GE(hb, 0);
  EXPECT_FALSE(pairs.together(ha, hb));  // one hand
  EXPECT_FALSE(pairs.together(ha, ta));  // held or on the table, not both
  EXPECT_TRUE(pairs.together(ta, ca));
  EXPECT_TRUE(pairs.together(ha, ha));
}

TEST(GoalAgenda, BuildsATowerFromTheBottom) {
  const char* prob = R"((define (problem tower) (:domain BLOCKS) (:objects a b c d)
    (:init (clear a) (clear b) (clear c) (clear d) (ontable a) (ontable b) (ontable c) (ontable d) (handempty))
    (:goal (and (on a b) (on b c) (on c d)))))";
  Grounded g = groundTexts(readFile(dataPath("ipc/blocks/domain.pddl")), prob);
  GoalAgenda agenda(*g.task);
  ASSERT_EQ(agenda.groups().size(), 3u);
  EXPECT_EQ(g.task->factText(agenda.groups()[0][0]), "(on c d)");
  EXPECT_EQ(g.task->factText(agenda.groups()[1][0]), "(on b c)");
  EXPECT_EQ(g.task->factText(agenda.groups()[2][0]), "(on a b)");
  EXPECT_TRUE(agenda.usedMutexes());
  // Independent goals stay in one group.
  Grounded log = groundFiles("ipc/logistics00/domain.pddl", "ipc/logistics00/probLOGISTICS-4-0.pddl");
  EXPECT_EQ(GoalAgenda(*log.task).groups().size(), 1u);
}

TEST(Search, EnforcedHillClimbingAloneFindsValidPlans) {
  for (auto [d, p] : {std::pair<const char*, const char*>{"ipc/gripper/domain.pddl", "ipc/gripper/prob03.pddl"},
                      {"ipc/logistics00/domain.pddl", "ipc/logistics00/probLOGISTICS-4-0.pddl"},
                      {"thesis/domain.pddl", "thesis/house.pddl"}}) {
    SCOPED_TRACE(p);
    Grounded g = groundFiles(d, p);
    FFHeuristic h(*g.task);
    SearchLimits limits(10);
    EnforcedHillClimbing ehc(*g.task, h, limits);
    ASSERT_EQ(ehc.search(), SearchStatus::kSolved);
    auto v = PlanValidator(*g.lifted).validate(steps(*g.task, ehc.plan()));
    EXPECT_TRUE(v.valid) << v.error;
    EXPECT_GT(ehc.statistics().evaluated, 0u);
  }
}

TEST(Search, GreedyBestFirstAloneFindsValidPlansWithEitherHeuristic) {
  Grounded g = groundFiles("ipc/blocks/domain.pddl", "ipc/blocks/probBLOCKS-6-0.pddl");
  SearchLimits limits(10);
  FFHeuristic ff(*g.task);
  GreedyBestFirstSearch gbfs(*g.task, ff, limits);
  ASSERT_EQ(gbfs.search(), SearchStatus::kSolved);
  auto v = PlanValidator(*g.lifted).validate(steps(*g.task, gbfs.plan()));
  EXPECT_TRUE(v.valid) << v.error;
  // The searches only know the Heuristic interface: the goal count works too (no helpful ops).
  Grounded gr = groundFiles("ipc/gripper/domain.pddl", "ipc/gripper/prob01.pddl");
  GoalCountHeuristic count(*gr.task);
  GreedyBestFirstSearch plain(*gr.task, count, limits);
  ASSERT_EQ(plain.search(), SearchStatus::kSolved);
  v = PlanValidator(*gr.lifted).validate(steps(*gr.task, plain.plan()));
  EXPECT_TRUE(v.valid) << v.error;
}

TEST(Search, EnforcedHillClimbingGivesUpWhereOnlyTheCompleteSearchKnows) {
  Grounded g = groundTexts(kDoors, lightsAndDoors(3));
  ASSERT_TRUE(g.task);
  FFHeuristic h(*g.task);
  SearchLimits limits(10);
  EnforcedHillClimbing ehc(*g.task, h, limits);
  EXPECT_EQ(ehc.search(), SearchStatus::kFailed);
  GreedyBestFirstSearch gbfs(*g.task, h, limits);
  EXPECT_EQ(gbfs.search(), SearchStatus::kExhausted);
  // 2^3 light states with the key and no door open; opening a door is a dead end, seen by h.
  EXPECT_EQ(gbfs.statistics().expanded, 8u);
}

TEST(Planner, PlanFoundOnEveryFixtureDomain) {
  // The fixture's first problem of each shared domain that FF-style search solves in well under a
  // second (tidybot and barman need longer and are left to the benchmark). The limit only
  // stops a runaway search: how fast is bench/'s question, and a loaded CI machine (childsnack
  // took over 20 s of wall clock at a load of 30) must not turn a solved task into a failure.
  for (const char* dp :
       {"blocks/probBLOCKS-4-0", "childsnack-sat14-strips/child-snack_pfile05", "depot/p01", "driverlog/p01",
        "freecell/p01", "gripper/prob01", "hanoi/pfile4", "logistics00/probLOGISTICS-4-0", "logistics98/prob01",
        "miconic/s1-0", "mprime/prob01", "rovers/p01", "satellite/p01-pfile1", "zenotravel/p01"}) {
    SCOPED_TRACE(dp);
    const std::string dir = std::string(dp).substr(0, std::string(dp).find('/'));
    PlannerOptions opt;
    opt.time_limit_s = 600;
    PlannerResult r = solveFiles("ipc/" + dir + "/domain.pddl", "ipc/" + std::string(dp) + ".pddl", opt);
    EXPECT_EQ(r.outcome, PlanOutcome::kPlanFound) << r.message;
    EXPECT_FALSE(r.steps.empty());
  }
}

TEST(Planner, ThesisProblems) {
  for (const char* p : {"swap", "blocks-world-task34", "house"}) {
    SCOPED_TRACE(p);
    PlannerResult r = solveFiles("thesis/domain.pddl", std::string("thesis/") + p + ".pddl");
    EXPECT_EQ(r.outcome, PlanOutcome::kPlanFound) << r.message;
  }
  PlannerResult r = solveFiles("thesis/domain.pddl", "thesis/blocks-world-task34.pddl");
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.steps[0].pddl(), "(side-pp obj2 posM posB)");  // slide the whole pile: add beats delete
  r = solveFiles("thesis/domain.pddl", "thesis/blocks-world-task2.pddl");
  EXPECT_EQ(r.outcome, PlanOutcome::kUnsolvable);
  EXPECT_EQ(r.solved_by, "relaxed reachability");
  EXPECT_EQ(r.unreachable_goals, (std::vector<std::string>{"(on obj4 obj3)", "(on obj2 obj4)"}));
  EXPECT_FALSE(r.warnings.empty());
  // With the two stackable facts its tower needs, task 2 has a plan.
  std::string fixed = readFile(dataPath("thesis/blocks-world-task2.pddl"));
  fixed.replace(fixed.find("(flat posA)"), 0, "(stackable obj4 obj3) (stackable obj2 obj4) ");
  r = solveChecked(readFile(dataPath("thesis/domain.pddl")), fixed);
  EXPECT_EQ(r.outcome, PlanOutcome::kPlanFound) << r.message;
}

TEST(Planner, EmptyPlanWhenTheGoalAlreadyHolds) {
  PlannerResult r = solveChecked(kCorridor, corridorProblem("l2", "(at l2)"));
  EXPECT_EQ(r.outcome, PlanOutcome::kEmptyPlan);
  EXPECT_TRUE(r.steps.empty());
  r = solveChecked(kCorridor, corridorProblem("l2", ""));  // (and) with nothing in it
  EXPECT_EQ(r.outcome, PlanOutcome::kEmptyPlan);
}

TEST(Planner, UnsolvableProvedByExhaustingTheSearch) {
  PlannerResult r = solveChecked(kDoors, lightsAndDoors(4));
  EXPECT_EQ(r.outcome, PlanOutcome::kUnsolvable);
  EXPECT_EQ(r.solved_by, "greedy best-first search");
  EXPECT_TRUE(r.unreachable_goals.empty());  // relaxed, every goal is reachable
  EXPECT_NE(r.message.find("no plan exists"), std::string::npos);
}

TEST(Planner, UnsolvableProvedByRelaxedReachabilityCarriesHints) {
  // The corridor is broken between l1 and l2.
  PlannerResult r = solveChecked(kCorridor, R"((define (problem c) (:domain corridor) (:objects l0 l1 l2 l3)
    (:init (at l0) (next l0 l1) (next l1 l0) (next l2 l3)) (:goal (and (at l3) (visited l1)))))");
  EXPECT_EQ(r.outcome, PlanOutcome::kUnsolvable);
  EXPECT_EQ(r.solved_by, "relaxed reachability");
  EXPECT_EQ(r.unreachable_goals, std::vector<std::string>{"(at l3)"});
  EXPECT_TRUE(r.impossible_actions.empty());  // walking works, just not far enough
  EXPECT_TRUE(r.steps.empty());
  EXPECT_EQ(r.message, "no plan exists: 1 goal fact is unreachable even when delete effects are ignored");
}

TEST(Planner, TimeLimit) {
  PlannerOptions opt;
  opt.time_limit_s = 0.3;
  const double cpu0 = SearchLimits::threadCpuSeconds();
  PlannerResult r = solveChecked(readFile(dataPath("ipc/hanoi/domain.pddl")), hanoi(18), opt);
  EXPECT_EQ(r.outcome, PlanOutcome::kTimeLimit) << r.message;
  EXPECT_LT(SearchLimits::threadCpuSeconds() - cpu0, 2.0);  // stopped soon after the limit
  EXPECT_EQ(r.message.rfind("time limit of 0.3 s reached", 0), 0u);
  EXPECT_GT(r.search.evaluated, 0u);  // the counts survive the time-out
}

TEST(SearchLimits, TimeIsTheThreadsCpuTimeNotTheWallClock) {
  SearchLimits limits(0.05);
  // Waiting uses no CPU: a machine busy with other work does not use up the budget.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_NO_THROW(limits.checkNow());
  EXPECT_LT(limits.elapsedSeconds(), 0.05);
  // Working does; the wall-clock guard only keeps a broken clock from hanging the test.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  volatile double sink = 0;
  bool stopped = false;
  while (!stopped && std::chrono::steady_clock::now() < give_up) {
    for (int i = 0; i < 10000; ++i) sink = sink + 1e-9 * i;
    try {
      limits.checkNow();
    } catch (const LimitExceeded& e) {
      EXPECT_EQ(e.kind(), LimitExceeded::kTime);
      stopped = true;
    }
  }
  EXPECT_TRUE(stopped);
  EXPECT_GE(limits.elapsedSeconds(), 0.05);
}

TEST(Planner, MemoryLimit) {
  PlannerOptions opt;
  opt.time_limit_s = 60;
  opt.memory_limit_mb = std::size_t(SearchLimits::residentMb()) + 24;
  PlannerResult r = solveChecked(kDoors, lightsAndDoors(24), opt);
  EXPECT_EQ(r.outcome, PlanOutcome::kMemoryLimit) << r.message;
  EXPECT_EQ(r.message.rfind("memory limit of", 0), 0u);
}

TEST(Planner, ParseErrorsAreAnOutcomeNotAnException) {
  PlannerResult r = Planner().solve("(define (domain d)", "dom.pddl", "", "prob.pddl");
  EXPECT_EQ(r.outcome, PlanOutcome::kParseError);
  EXPECT_EQ(r.message,
            "dom.pddl:1:1: error: unbalanced '(': this list is never closed (1 ')' missing at the end of the file)");
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

// Width-based search and the interleaved portfolio: the novelty table on hand-made states, best-first
// width search (complete and pruned) on the fixture domains and on tasks whose answer is known,
// InterleavedSearch's rules (the first to settle wins, a search that gives up leaves the others
// to it, turns in steps make it repeatable), and the Planner's lama+bfws configuration.
#include <gtest/gtest.h>

#include <memory>

#include "iropro/planner/best_first_width_search.h"
#include "iropro/planner/ff_heuristic.h"
#include "iropro/planner/grounder.h"
#include "iropro/planner/interleaved_search.h"
#include "iropro/planner/landmark_count_heuristic.h"
#include "iropro/planner/landmark_graph.h"
#include "iropro/planner/lazy_multi_queue_search.h"
#include "iropro/planner/novelty_table.h"
#include "test_util.h"

using namespace iropro::planner;
using iropro::planner::testing::dataPath;
using iropro::planner::testing::Grounded;
using iropro::planner::testing::groundTexts;
using iropro::planner::testing::PlanValidator;
using iropro::planner::testing::readFile;
using iropro::planner::testing::solveChecked;
using iropro::planner::testing::solveFiles;
using iropro::planner::testing::Validation;

namespace {

Grounded groundFiles(const std::string& domain_rel, const std::string& problem_rel) {
  return groundTexts(readFile(dataPath(domain_rel)), readFile(dataPath(problem_rel)));
}

bool planReachesGoal(const Grounded& g, const std::vector<int>& plan) {
  std::vector<PlanStep> steps;
  for (int op : plan) steps.push_back(PlanStep{g.task->operatorName(op), g.task->operatorArguments(op)});
  Validation v = PlanValidator(*g.lifted).validate(steps);
  EXPECT_TRUE(v.valid) << v.error;
  return v.valid;
}

// Three lights and a key that opens one of two doors: the goal wants both doors open.
const char* kDoors = R"((define (domain doors) (:requirements :strips)
  (:predicates (key) (door ?d) (open ?d) (light ?l) (on ?l))
  (:action unlock :parameters (?d) :precondition (and (key) (door ?d)) :effect (and (open ?d) (not (key))))
  (:action switch-on :parameters (?l) :precondition (light ?l) :effect (on ?l))
  (:action switch-off :parameters (?l) :precondition (on ?l) :effect (not (on ?l)))))";
const char* kDoorsProblem =
    "(define (problem ld) (:domain doors) (:objects l0 l1 l2 d1 d2) (:init (key) (door d1) (door d2) "
    "(light l0) (light l1) (light l2)) (:goal (and (open d1) (open d2) (on l0) (on l1) (on l2))))";

const char* kFixtures[] = {"barman-sat14-strips/p1-11-4-15",
                           "blocks/probBLOCKS-6-0",
                           "childsnack-sat14-strips/child-snack_pfile05",
                           "depot/p01",
                           "driverlog/p01",
                           "freecell/p01",
                           "gripper/prob03",
                           "hanoi/pfile4",
                           "logistics98/prob01",
                           "miconic/s1-0",
                           "rovers/p01",
                           "satellite/p01-pfile1",
                           "zenotravel/p01"};

std::string dirOf(const std::string& dp) { return dp.substr(0, dp.find('/')); }

}  // namespace

TEST(NoveltyTable, WidthOneTwoAndMoreWithinAPartition) {
  NoveltyTable t(6);
  EXPECT_EQ(t.evaluate(0, {0, 1}), 1);     // nothing seen yet
  EXPECT_EQ(t.evaluate(0, {0, 1}), 3);     // the same state again: not novel
  EXPECT_EQ(t.evaluate(0, {0, 2}), 1);     // fact 2 is new
  EXPECT_EQ(t.evaluate(0, {1, 2}), 2);     // 1 and 2 seen, but never together
  EXPECT_EQ(t.evaluate(0, {0, 1, 2}), 3);  // every pair seen: (0 1), (0 2), (1 2)
  EXPECT_EQ(t.evaluate(7, {0, 1}), 1);     // another partition knows nothing
  EXPECT_EQ(t.partitions(), 2u);
}

TEST(NoveltyTable, LookingDoesNotRecord) {
  NoveltyTable t(4);
  EXPECT_EQ(t.evaluate(0, {0, 1}, nullptr, false), 1);
  EXPECT_EQ(t.evaluate(0, {0, 1}, nullptr, false), 1);  // still new
  EXPECT_EQ(t.evaluate(0, {0, 1}), 1);
  EXPECT_EQ(t.evaluate(0, {0, 1}, nullptr, false), 3);
}

TEST(NoveltyTable, OnlyTuplesWithNewFactsWhenTheParentSharesThePartition) {
  NoveltyTable full(5), incremental(5);
  // Parent {0 1 2}, then child {0 1 3}: fact 3 is the new one.
  full.evaluate(0, {0, 1, 2});
  incremental.evaluate(0, {0, 1, 2});
  const std::vector<int> added{3};
  EXPECT_EQ(full.evaluate(0, {0, 1, 3}), incremental.evaluate(0, {0, 1, 3}, &added));
  // A grandchild {0 2 3}: every single fact seen; the pair (2 3) is new in both ways of counting.
  const std::vector<int> added2{2};
  EXPECT_EQ(full.evaluate(0, {0, 2, 3}), 2);
  EXPECT_EQ(incremental.evaluate(0, {0, 2, 3}, &added2), 2);
}

TEST(NoveltyTable, WithoutRoomForPairsOnlyWidthOneIsToldApart) {
  NoveltyTable t(6);
  t.setPairBudget(0);
  EXPECT_EQ(t.evaluate(0, {0, 1}), 1);
  EXPECT_EQ(t.evaluate(0, {0, 2}), 1);
  EXPECT_EQ(t.evaluate(0, {1, 2}), 3);  // a new pair, but pairs are not tracked
  NoveltyTable w1(6);
  w1.setMaxWidth(1);
  w1.evaluate(0, {0, 1});
  w1.evaluate(0, {0, 2});
  EXPECT_EQ(w1.evaluate(0, {1, 2}), 3);
}

TEST(BestFirstWidthSearch, ValidPlansOnTheFixtureDomains) {
  for (const char* dp : kFixtures) {
    SCOPED_TRACE(dp);
    Grounded g = groundFiles("ipc/" + dirOf(dp) + "/domain.pddl", "ipc/" + std::string(dp) + ".pddl");
    ASSERT_TRUE(g.task);
    for (int prune : {0, 2}) {
      SCOPED_TRACE(prune);
      SearchLimits limits(60);
      FFHeuristic h(*g.task);
      BestFirstWidthSearch s(*g.task, h, limits);
      s.setPruneAbove(prune);
      const SearchStatus st = s.search();
      if (prune == 0) EXPECT_EQ(st, SearchStatus::kSolved);
      if (st == SearchStatus::kSolved) EXPECT_TRUE(planReachesGoal(g, s.plan()));
    }
  }
}

TEST(BestFirstWidthSearch, WithTheLandmarkCountAsProgress) {
  for (const char* dp : {"barman-sat14-strips/p1-11-4-15", "blocks/probBLOCKS-6-0", "hanoi/pfile4", "gripper/prob03"}) {
    SCOPED_TRACE(dp);
    Grounded g = groundFiles("ipc/" + dirOf(dp) + "/domain.pddl", "ipc/" + std::string(dp) + ".pddl");
    SearchLimits limits(60);
    FFHeuristic h(*g.task);
    auto graph = std::make_shared<LandmarkGraph>(*g.task);
    LandmarkCountHeuristic lm(*g.task, graph);
    lm.setComputePreferred(false);
    BestFirstWidthSearch s(*g.task, h, limits);
    s.setProgressMeasure(&lm);
    ASSERT_EQ(s.search(), SearchStatus::kSolved);
    EXPECT_TRUE(planReachesGoal(g, s.plan()));
  }
}

TEST(BestFirstWidthSearch, CompleteProvesUnsolvablePrunedOnlyGivesUp) {
  Grounded g = groundTexts(kDoors, kDoorsProblem);
  ASSERT_TRUE(g.task);
  {
    SearchLimits limits;
    FFHeuristic h(*g.task);
    BestFirstWidthSearch s(*g.task, h, limits);
    EXPECT_EQ(s.search(), SearchStatus::kExhausted);
    EXPECT_EQ(s.pruned(), 0u);
  }
  {
    SearchLimits limits;
    FFHeuristic h(*g.task);
    BestFirstWidthSearch s(*g.task, h, limits);
    s.setPruneAbove(1);
    EXPECT_EQ(s.search(), SearchStatus::kFailed);  // it dropped states: no proof
    EXPECT_GT(s.pruned(), 0u);
  }
}

TEST(BestFirstWidthSearch, StepsGiveTheSamePlanAsOneRun) {
  Grounded g = groundFiles("ipc/blocks/domain.pddl", "ipc/blocks/probBLOCKS-6-0.pddl");
  SearchLimits l1, l2;
  FFHeuristic h1(*g.task), h2(*g.task);
  BestFirstWidthSearch whole(*g.task, h1, l1), sliced(*g.task, h2, l2);
  ASSERT_EQ(whole.search(), SearchStatus::kSolved);
  sliced.begin();
  int turns = 0;
  while (!sliced.step(3)) ++turns;
  EXPECT_GT(turns, 1);
  EXPECT_EQ(sliced.status(), SearchStatus::kSolved);
  EXPECT_EQ(sliced.plan(), whole.plan());
  EXPECT_EQ(sliced.statistics().expanded, whole.statistics().expanded);
}

TEST(LazyLandmarkSearch, StepsGiveTheSamePlanAsOneRun) {
  Grounded g = groundFiles("ipc/gripper/domain.pddl", "ipc/gripper/prob03.pddl");
  auto graph = std::make_shared<LandmarkGraph>(*g.task);
  SearchLimits l1, l2;
  FFHeuristic h1(*g.task), h2(*g.task);
  LandmarkCountHeuristic lm1(*g.task, graph), lm2(*g.task, graph);
  LazyMultiQueueSearch whole(*g.task, {&h1, &lm1}, l1), sliced(*g.task, {&h2, &lm2}, l2);
  ASSERT_EQ(whole.search(), SearchStatus::kSolved);
  sliced.begin();
  while (!sliced.step(5)) {
  }
  EXPECT_EQ(sliced.status(), SearchStatus::kSolved);
  EXPECT_EQ(sliced.plan(), whole.plan());
}

namespace {
/// A steppable search that gives up after `steps` steps, or never ends, or finds nothing.
class GivesUp : public SteppableSearch {
 public:
  GivesUp(const GroundTask& t, Heuristic& h, SearchLimits& l, uint64_t steps)
      : SteppableSearch(t, h, l), left_(steps) {}
  void begin() override { done_ = false; }
  bool step(uint64_t n) override {
    stats_.expanded += std::min(n, left_);
    stats_.generated += std::min(n, left_);
    if (n >= left_) return finish(SearchStatus::kFailed);
    left_ -= n;
    return false;
  }
  std::string name() const override { return "gives up"; }

 private:
  uint64_t left_;
};
}  // namespace

TEST(InterleavedSearch, TheFirstToSettleWinsAndStatisticsAddUp) {
  Grounded g = groundFiles("ipc/blocks/domain.pddl", "ipc/blocks/probBLOCKS-6-0.pddl");
  SearchLimits limits;
  FFHeuristic h(*g.task);
  GivesUp quitter(*g.task, h, limits, 25);
  BestFirstWidthSearch width(*g.task, h, limits);
  InterleavedSearch portfolio(*g.task, h, limits);
  portfolio.add(&quitter, 1);
  portfolio.add(&width, 0.5);
  portfolio.setTurnWork(10);
  ASSERT_EQ(portfolio.search(), SearchStatus::kSolved);
  EXPECT_EQ(portfolio.winner(), &width);
  EXPECT_EQ(portfolio.plan(), width.plan());
  EXPECT_TRUE(planReachesGoal(g, portfolio.plan()));
  EXPECT_EQ(portfolio.statistics().expanded, 25 + width.statistics().expanded);
  EXPECT_EQ(portfolio.name(), "interleaved portfolio of gives up and best-first width search");
}

TEST(InterleavedSearch, ACompleteSearchRunningOutProvesThereIsNoPlan) {
  Grounded g = groundTexts(kDoors, kDoorsProblem);
  SearchLimits limits;
  FFHeuristic h(*g.task);
  GivesUp never(*g.task, h, limits, UINT64_MAX);
  BestFirstWidthSearch width(*g.task, h, limits);
  InterleavedSearch portfolio(*g.task, h, limits);
  portfolio.add(&never);
  portfolio.add(&width);
  EXPECT_EQ(portfolio.search(), SearchStatus::kExhausted);
  EXPECT_EQ(portfolio.winner(), &width);
}

TEST(InterleavedSearch, FailsOnlyWhenEverySearchGaveUp) {
  Grounded g = groundTexts(kDoors, kDoorsProblem);
  SearchLimits limits;
  FFHeuristic h(*g.task);
  GivesUp a(*g.task, h, limits, 3), b(*g.task, h, limits, 7);
  InterleavedSearch portfolio(*g.task, h, limits);
  portfolio.add(&a);
  portfolio.add(&b);
  portfolio.setTurnWork(2);
  EXPECT_EQ(portfolio.search(), SearchStatus::kFailed);
  EXPECT_EQ(portfolio.winner(), nullptr);
  EXPECT_EQ(portfolio.statistics().expanded, 10u);
}

TEST(Planner, LamaAndWidthInTurnsOnTheFixtureDomains) {
  PlannerOptions opt;
  opt.time_limit_s = 60;
  opt.enforced_hill_climbing = false;
  opt.complete_search = PlannerOptions::CompleteSearch::kLandmarksAndWidth;
  std::vector<std::string> first;
  for (const char* dp : kFixtures) {
    SCOPED_TRACE(dp);
    PlannerResult r = solveFiles("ipc/" + dirOf(dp) + "/domain.pddl", "ipc/" + std::string(dp) + ".pddl", opt);
    ASSERT_EQ(r.outcome, PlanOutcome::kPlanFound) << r.message;
    EXPECT_NE(r.solved_by.find(" (in turns with "), std::string::npos) << r.solved_by;
    first.push_back(formatPlan(r.steps));
  }
  // Turns are counted in steps, not seconds: the same plans again.
  for (size_t i = 0; i < std::size(kFixtures); ++i) {
    const std::string dp = kFixtures[i];
    PlannerResult r = solveFiles("ipc/" + dirOf(dp) + "/domain.pddl", "ipc/" + dp + ".pddl", opt);
    EXPECT_EQ(formatPlan(r.steps), first[i]) << dp;
  }
}

TEST(Planner, LamaAndWidthInTurnsProvesUnsolvable) {
  PlannerOptions opt;
  opt.enforced_hill_climbing = false;
  opt.complete_search = PlannerOptions::CompleteSearch::kLandmarksAndWidth;
  PlannerResult r = solveChecked(kDoors, kDoorsProblem, opt);
  EXPECT_EQ(r.outcome, PlanOutcome::kUnsolvable) << r.message;
  EXPECT_EQ(r.solved_by, "lazy greedy search on h_FF + landmark count (in turns with best-first width search)");
}

TEST(Planner, PrunedWidthSearchAloneSaysItGaveUp) {
  PlannerOptions opt;
  opt.enforced_hill_climbing = false;
  opt.complete_search = PlannerOptions::CompleteSearch::kWidth;
  opt.width_prune_above = 1;
  PlannerResult r = solveChecked(kDoors, kDoorsProblem, opt);
  EXPECT_EQ(r.outcome, PlanOutcome::kUnsolvable);
  EXPECT_EQ(r.message, "best-first width search gave up (it drops states that are not novel): no plan found");
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

// Landmarks: the graph found by back-chaining on tasks where the landmarks are known by hand, the
// landmark count along a plan, and LAMA's lazy search (h_FF + landmark count) as the Planner's
// complete search: valid plans on the fixture domains, including barman, where FF's strategy
// finds none in reasonable time; and a proof of unsolvability by exhausting the states.
#include <gtest/gtest.h>

#include <algorithm>

#include "iropro/planner/ff_heuristic.h"
#include "iropro/planner/grounder.h"
#include "iropro/planner/landmark_count_heuristic.h"
#include "iropro/planner/landmark_graph.h"
#include "iropro/planner/lazy_multi_queue_search.h"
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

std::vector<std::string> landmarkTexts(const GroundTask& t, const LandmarkGraph& g) {
  std::vector<std::string> out;
  for (int i = 0; i < g.size(); ++i) out.push_back(t.factText(g.fact(i)));
  std::sort(out.begin(), out.end());
  return out;
}

const char* kCorridor = R"((define (domain corridor) (:requirements :strips)
  (:predicates (at ?l) (next ?a ?b) (visited ?l))
  (:action walk :parameters (?a ?b) :precondition (and (at ?a) (next ?a ?b))
    :effect (and (at ?b) (visited ?b) (not (at ?a))))))";

}  // namespace

TEST(LandmarkGraph, CorridorLandmarksAreEveryPlaceOnTheWay) {
  // l0 - l1 - l2 - l3, a dead-end side room l1 - s: to reach l3 one must be at l1 and l2 first.
  Grounded g = groundTexts(kCorridor,
                           "(define (problem c) (:domain corridor) (:objects l0 l1 l2 l3 s) (:init (at l0) "
                           "(next l0 l1) (next l1 l0) (next l1 l2) (next l2 l1) (next l2 l3) (next l1 s) "
                           "(next s l1)) (:goal (and (at l3))))");
  ASSERT_TRUE(g.task);
  LandmarkGraph lm(*g.task);
  EXPECT_EQ(landmarkTexts(*g.task, lm), (std::vector<std::string>{"(at l0)", "(at l1)", "(at l2)", "(at l3)"}));
  // Ordered: at l2 right before at l3, at l1 right before at l2.
  for (int i = 0; i < lm.size(); ++i) {
    const std::string f = g.task->factText(lm.fact(i));
    if (f == "(at l3)") {
      ASSERT_EQ(lm.parents(i).size(), 1u);
      EXPECT_EQ(g.task->factText(lm.fact(lm.parents(i)[0])), "(at l2)");
      EXPECT_TRUE(lm.isGoal(i));
    }
    if (f == "(at l2)") {
      ASSERT_EQ(lm.parents(i).size(), 1u);
      EXPECT_EQ(g.task->factText(lm.fact(lm.parents(i)[0])), "(at l1)");
      EXPECT_FALSE(lm.isGoal(i));
    }
  }
}

TEST(LandmarkGraph, BlocksTowerNeedsEachBlockInHand) {
  const char* prob = R"((define (problem tower) (:domain BLOCKS) (:objects a b c)
    (:init (clear a) (clear b) (clear c) (ontable a) (ontable b) (ontable c) (handempty))
    (:goal (and (on a b) (on b c)))))";
  Grounded g = groundTexts(readFile(dataPath("ipc/blocks/domain.pddl")), prob);
  ASSERT_TRUE(g.task);
  LandmarkGraph lm(*g.task);
  std::vector<std::string> texts = landmarkTexts(*g.task, lm);
  for (const char* f : {"(holding a)", "(holding b)", "(on a b)", "(on b c)", "(clear c)", "(clear b)"})
    EXPECT_NE(std::find(texts.begin(), texts.end(), f), texts.end()) << f;
  EXPECT_EQ(std::find(texts.begin(), texts.end(), "(holding c)"), texts.end());  // c never moves

  // The landmark count: every landmark not true initially (holding a, holding b, on a b, on b c)
  // at the start, and it falls to 0 along a plan that reaches the goal.
  LandmarkCountHeuristic h(*g.task, std::make_shared<LandmarkGraph>(*g.task));
  std::vector<StateWord> s = initialState(*g.task);
  h.reachedInitialState(0, s.data());
  EXPECT_EQ(h.evaluate(s.data()), 4);
  EXPECT_FALSE(h.helpfulOperators().empty());
  PlannerOptions opt;
  opt.enforced_hill_climbing = false;
  opt.complete_search = PlannerOptions::CompleteSearch::kLandmarks;
  PlannerResult r = solveChecked(readFile(dataPath("ipc/blocks/domain.pddl")), prob, opt);
  ASSERT_EQ(r.outcome, PlanOutcome::kPlanFound) << r.message;
  EXPECT_EQ(r.steps.size(), 4u);  // pick-up b, stack b c, pick-up a, stack a b
  EXPECT_EQ(r.solved_by, "lazy greedy search on h_FF + landmark count");
}

TEST(LazyLandmarkSearch, ValidPlansOnTheFixtureDomains) {
  PlannerOptions opt;
  opt.time_limit_s = 60;
  opt.enforced_hill_climbing = false;
  opt.complete_search = PlannerOptions::CompleteSearch::kLandmarks;
  for (const char* dp :
       {"barman-sat14-strips/p1-11-4-15", "blocks/probBLOCKS-6-0", "childsnack-sat14-strips/child-snack_pfile05",
        "depot/p01", "driverlog/p01", "freecell/p01", "gripper/prob03", "hanoi/pfile4", "logistics98/prob01",
        "miconic/s1-0", "rovers/p01", "satellite/p01-pfile1", "zenotravel/p01"}) {
    SCOPED_TRACE(dp);
    const std::string dir = std::string(dp).substr(0, std::string(dp).find('/'));
    PlannerResult r = solveFiles("ipc/" + dir + "/domain.pddl", "ipc/" + std::string(dp) + ".pddl", opt);
    EXPECT_EQ(r.outcome, PlanOutcome::kPlanFound) << r.message;
    EXPECT_FALSE(r.steps.empty());
  }
}

TEST(LazyLandmarkSearch, ProvesUnsolvableByExhaustion) {
  const char* doors = R"((define (domain doors) (:requirements :strips)
    (:predicates (key) (door ?d) (open ?d) (light ?l) (on ?l))
    (:action unlock :parameters (?d) :precondition (and (key) (door ?d)) :effect (and (open ?d) (not (key))))
    (:action switch-on :parameters (?l) :precondition (light ?l) :effect (on ?l))
    (:action switch-off :parameters (?l) :precondition (on ?l) :effect (not (on ?l)))))";
  const char* prob =
      "(define (problem ld) (:domain doors) (:objects l0 l1 l2 d1 d2) (:init (key) (door d1) (door d2) "
      "(light l0) (light l1) (light l2)) (:goal (and (open d1) (open d2) (on l0) (on l1) (on l2))))";
  PlannerOptions opt;
  opt.enforced_hill_climbing = false;
  opt.complete_search = PlannerOptions::CompleteSearch::kLandmarks;
  PlannerResult r = solveChecked(doors, prob, opt);
  EXPECT_EQ(r.outcome, PlanOutcome::kUnsolvable) << r.message;
  EXPECT_EQ(r.solved_by, "lazy greedy search on h_FF + landmark count");
  EXPECT_EQ(r.search.expanded, 8u);  // the 2^3 light states with the key; a door opened is a dead end
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

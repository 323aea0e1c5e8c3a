// Grounding: counts on small problems checked by hand, static pruning, negative preconditions
// compiled into complementary facts, delete-then-add, and the hint material for tasks that
// relaxed reachability already proves unsolvable.
#include <gtest/gtest.h>

#include <algorithm>

#include "iropro/planner/grounder.h"
#include "iropro/planner/pddl_parser.h"
#include "iropro/planner/state_registry.h"
#include "test_util.h"

using namespace iropro::planner;
using iropro::planner::testing::dataPath;
using iropro::planner::testing::readFile;

namespace {

GroundingResult ground(const std::string& domain, const std::string& problem, bool prune = true) {
  auto task = std::make_shared<LiftedTask>(parseTask(domain, "domain", problem, "problem"));
  Grounder g(task);
  g.setPruneIrrelevant(prune);
  return g.ground();
}

std::vector<std::string> texts(const GroundTask& t, IdRange facts) {
  std::vector<std::string> out;
  for (int f : facts) out.push_back(t.factText(f));
  std::sort(out.begin(), out.end());
  return out;
}

int findOperator(const GroundTask& t, const std::string& text) {
  for (int o = 0; o < t.numOperators(); ++o)
    if (t.operatorText(o) == text) return o;
  return -1;
}

// A robot in three rooms, where only a and b are connected; three balls, b3 in the unreachable c.
const char* kRoomsDomain = R"((define (domain rooms) (:requirements :strips :typing)
  (:types room ball)
  (:predicates (at-robby ?r - room) (at ?b - ball ?r - room) (carry ?b - ball) (free) (connected ?x ?y - room))
  (:action move :parameters (?from ?to - room)
    :precondition (and (at-robby ?from) (connected ?from ?to))
    :effect (and (at-robby ?to) (not (at-robby ?from))))
  (:action pick :parameters (?b - ball ?r - room)
    :precondition (and (at ?b ?r) (at-robby ?r) (free))
    :effect (and (carry ?b) (not (at ?b ?r)) (not (free))))
  (:action drop :parameters (?b - ball ?r - room)
    :precondition (and (carry ?b) (at-robby ?r))
    :effect (and (at ?b ?r) (free) (not (carry ?b)))))
)";
const char* kRoomsProblem = R"((define (problem p) (:domain rooms)
  (:objects a b c - room b1 b2 b3 - ball)
  (:init (at-robby a) (at b1 a) (at b2 b) (at b3 c) (free) (connected a b) (connected b a))
  (:goal (and (at b1 b) (at b2 a))))
)";

}  // namespace

TEST(IdLists, InvertedListsNameEveryListThatHoldsAnItem) {
  IdLists ops;  // operator -> facts, as GroundTask::pre/add hold them
  ops.add({2, 0});
  ops.add({});
  ops.add({0, 3});
  ops.add({2});
  IdLists facts = invertIdLists(ops, 5);  // fact -> operators
  ASSERT_EQ(facts.size(), 5);
  auto list = [&](int f) { return std::vector<int>(facts[f].begin(), facts[f].end()); };
  EXPECT_EQ(list(0), (std::vector<int>{0, 2}));
  EXPECT_TRUE(list(1).empty());
  EXPECT_EQ(list(2), (std::vector<int>{0, 3}));
  EXPECT_EQ(list(3), (std::vector<int>{2}));
  EXPECT_TRUE(list(4).empty());                      // an item no list holds
  EXPECT_EQ(invertIdLists(IdLists(), 2).size(), 2);  // no lists at all
}

TEST(Grounder, CountsOfASmallTaskCheckedByHand) {
  GroundingResult r = ground(kRoomsDomain, kRoomsProblem);
  ASSERT_TRUE(r.task);
  // connected is static. Fluent atoms reachable: at-robby a/b; at b1 a/b, b2 a/b, b3 c; carry b1/b2;
  // free. Actions: move a->b, b->a; pick and drop of b1 and b2 in a and b (the robot never gets to
  // c, and connected rules out a->a, a->c, ...).
  EXPECT_EQ(r.stats.static_predicates, 1);
  EXPECT_EQ(r.stats.reachable_atoms, 10);
  EXPECT_EQ(r.stats.instantiated_actions, 10);
  EXPECT_EQ(r.stats.reachable_operators, 10);
  // (at b3 c) is true from the start, never deleted, and needed by nothing: it disappears.
  EXPECT_EQ(r.task->numFacts(), 9);
  EXPECT_EQ(r.task->numOperators(), 10);
  EXPECT_TRUE(r.unreachable_goals.empty());
  EXPECT_TRUE(r.impossible_actions.empty());
  const int pick = findOperator(*r.task, "(pick b1 a)");
  ASSERT_GE(pick, 0);
  EXPECT_EQ(texts(*r.task, r.task->preconditions(pick)),
            (std::vector<std::string>{"(at b1 a)", "(at-robby a)", "(free)"}));
  EXPECT_EQ(texts(*r.task, r.task->adds(pick)), (std::vector<std::string>{"(carry b1)"}));
  EXPECT_EQ(texts(*r.task, r.task->deletes(pick)), (std::vector<std::string>{"(at b1 a)", "(free)"}));
  EXPECT_EQ(findOperator(*r.task, "(move a c)"), -1);
  EXPECT_EQ(findOperator(*r.task, "(pick b3 c)"), -1);

  GroundingResult all = ground(kRoomsDomain, kRoomsProblem, /*prune=*/false);
  EXPECT_EQ(all.task->numFacts(), 10);
  EXPECT_EQ(all.task->numOperators(), 10);
}

TEST(Grounder, BlocksWorldWithFourBlocks) {
  // 4 pick-up + 4 put-down + 16 stack + 16 unstack (relaxed reachability cannot rule out
  // (stack a a)); facts: 16 on + 4 ontable + 4 clear + 4 holding + handempty.
  GroundingResult r =
      ground(readFile(dataPath("ipc/blocks/domain.pddl")), readFile(dataPath("ipc/blocks/probBLOCKS-4-0.pddl")));
  ASSERT_TRUE(r.task);
  EXPECT_EQ(r.stats.static_predicates, 0);
  EXPECT_EQ(r.stats.instantiated_actions, 40);
  EXPECT_EQ(r.task->numOperators(), 40);
  EXPECT_EQ(r.task->numFacts(), 29);
}

TEST(Grounder, EqualityRulesOutInstances) {
  const char* dom = R"((define (domain eq) (:requirements :strips :equality)
    (:predicates (at ?x) (loc ?x))
    (:action go :parameters (?a ?b) :precondition (and (at ?a) (loc ?b) (not (= ?a ?b))) :effect (and (at ?b) (not (at ?a))))))";
  const char* prob =
      "(define (problem p) (:domain eq) (:objects x y z) (:init (at x) (loc x) (loc y) (loc z)) (:goal (at z)))";
  GroundingResult r = ground(dom, prob);
  ASSERT_TRUE(r.task);
  EXPECT_EQ(r.stats.instantiated_actions, 6);  // 3 x 3 pairs minus the 3 with ?a = ?b
}

TEST(Grounder, NegativePreconditionsBecomeComplementaryFacts) {
  const char* dom = R"((define (domain lights) (:requirements :strips :negative-preconditions)
    (:predicates (lit ?l) (switch ?l))
    (:action on :parameters (?l) :precondition (and (not (lit ?l)) (switch ?l)) :effect (lit ?l))
    (:action off :parameters (?l) :precondition (lit ?l) :effect (not (lit ?l)))))";
  const char* prob = R"((define (problem p) (:domain lights) (:objects l1 l2 l3)
    (:init (switch l1) (switch l2) (lit l2)) (:goal (and (lit l1) (not (lit l2))))))";
  GroundingResult r = ground(dom, prob);
  ASSERT_TRUE(r.task);
  const GroundTask& t = *r.task;
  // on l1, on l2 (l3 has no switch), off l1, off l2 (lit l3 never holds); facts lit l1/l2 and their
  // complements.
  EXPECT_EQ(r.stats.instantiated_actions, 4);
  EXPECT_EQ(t.numOperators(), 4);
  ASSERT_EQ(t.numFacts(), 4);
  std::vector<std::string> facts;
  for (int f = 0; f < t.numFacts(); ++f) facts.push_back(t.factText(f));
  std::sort(facts.begin(), facts.end());
  EXPECT_EQ(facts, (std::vector<std::string>{"(lit l1)", "(lit l2)", "(not (lit l1))", "(not (lit l2))"}));
  const int on1 = findOperator(t, "(on l1)");
  ASSERT_GE(on1, 0);
  EXPECT_EQ(texts(t, t.preconditions(on1)), (std::vector<std::string>{"(not (lit l1))"}));
  EXPECT_EQ(texts(t, t.adds(on1)), (std::vector<std::string>{"(lit l1)"}));
  EXPECT_EQ(texts(t, t.deletes(on1)), (std::vector<std::string>{"(not (lit l1))"}));
  const int off2 = findOperator(t, "(off l2)");
  EXPECT_EQ(texts(t, t.adds(off2)), (std::vector<std::string>{"(not (lit l2))"}));
  std::vector<std::string> init;
  for (int f : t.initialFacts()) init.push_back(t.factText(f));
  std::sort(init.begin(), init.end());
  EXPECT_EQ(init, (std::vector<std::string>{"(lit l2)", "(not (lit l1))"}));
  std::vector<std::string> goal;
  for (int f : t.goalFacts()) goal.push_back(t.factText(f));
  std::sort(goal.begin(), goal.end());
  EXPECT_EQ(goal, (std::vector<std::string>{"(lit l1)", "(not (lit l2))"}));
}

TEST(Grounder, DeleteThenAddKeepsTheFact) {
  // The thesis's side-pp deletes and adds (clear ?fromLoc); the add wins.
  GroundingResult r =
      ground(readFile(dataPath("thesis/domain.pddl")), readFile(dataPath("thesis/blocks-world-task34.pddl")));
  ASSERT_TRUE(r.task);
  const GroundTask& t = *r.task;
  const int op = findOperator(t, "(side-pp obj2 posM posB)");
  ASSERT_GE(op, 0);
  auto adds = texts(t, t.adds(op));
  auto dels = texts(t, t.deletes(op));
  EXPECT_NE(std::find(adds.begin(), adds.end(), "(clear posM)"), adds.end());
  EXPECT_EQ(std::find(dels.begin(), dels.end(), "(clear posM)"), dels.end());
  std::vector<StateWord> s = initialState(t), next(s.size());
  ASSERT_TRUE(isApplicable(t, op, s.data()));
  applyOperator(t, op, s.data(), next.data(), int(s.size()));
  int clear_posM = -1;
  for (int f = 0; f < t.numFacts(); ++f)
    if (t.factText(f) == "(clear posM)") clear_posM = f;
  ASSERT_GE(clear_posM, 0);
  EXPECT_TRUE(testFact(next.data(), clear_posM));
  EXPECT_TRUE(satisfiesGoal(t, next.data()));
}

TEST(Grounder, HintMaterialWhenTheGoalIsUnreachable) {
  const char* dom = R"((define (domain hints) (:requirements :strips :typing)
    (:types cube roof position)
    (:predicates (at ?x - object ?p - position) (wet ?r - roof) (shiny ?r - roof) (painted ?r - roof) (dull ?r - roof))
    (:action move-cube :parameters (?c - cube ?from ?to - position)
      :precondition (at ?c ?from) :effect (and (at ?c ?to) (not (at ?c ?from))))
    (:action paint :parameters (?r - roof) :precondition (wet ?r) :effect (painted ?r))
    (:action polish :parameters (?r - roof) :precondition (shiny ?r) :effect (dull ?r))
    (:action scratch :parameters (?r - roof) :precondition (dull ?r) :effect (not (shiny ?r)))))";
  const char* prob = R"((define (problem p) (:domain hints) (:objects r1 - roof pA pB - position)
    (:init (dull r1) (at r1 pA)) (:goal (and (painted r1) (at r1 pA)))))";
  GroundingResult r = ground(dom, prob);
  EXPECT_FALSE(r.task);
  EXPECT_EQ(r.unreachable_goals, std::vector<std::string>{"(painted r1)"});
  EXPECT_EQ(r.impossible_actions,
            (std::vector<std::string>{"move-cube: no object of type cube for ?c",
                                      "paint: (wet ?r) is never true: :init has no such fact and no action adds it",
                                      "polish: (shiny ?r) is never true and no action adds it"}));
}

TEST(Grounder, ThesisTaskTwoAsPrintedIsUnsolvable) {
  // Appendix F's task 2 has no (stackable obj4 obj3) nor (stackable obj2 obj4): the tower of its
  // goal cannot be built, and relaxed reachability already shows it.
  GroundingResult r =
      ground(readFile(dataPath("thesis/domain.pddl")), readFile(dataPath("thesis/blocks-world-task2.pddl")));
  EXPECT_FALSE(r.task);
  EXPECT_EQ(r.unreachable_goals, (std::vector<std::string>{"(on obj4 obj3)", "(on obj2 obj4)"}));
  ASSERT_EQ(r.impossible_actions.size(), 1u);
  EXPECT_EQ(r.impossible_actions[0].rfind("side-pp: its negative precondition (not (clear ?obj))", 0), 0u);
}

TEST(Grounder, GoalsOnStaticFactsAndEqualityAreSettledWhileGrounding) {
  const char* dom = R"((define (domain s) (:requirements :strips :equality)
    (:predicates (road ?a ?b) (at ?a))
    (:action go :parameters (?a ?b) :precondition (and (at ?a) (road ?a ?b)) :effect (and (at ?b) (not (at ?a))))))";
  GroundingResult r = ground(dom, R"((define (problem p) (:domain s) (:objects x y)
    (:init (at x) (road x y)) (:goal (and (at y) (road x y) (not (road y x)) (not (= x y))))))");
  ASSERT_TRUE(r.task);
  EXPECT_EQ(r.task->goalFacts().size(), 1u);  // only (at y) is left to achieve
  GroundingResult bad = ground(dom, R"((define (problem p) (:domain s) (:objects x y)
    (:init (at x) (road x y)) (:goal (and (at y) (road y x) (= x y)))))");
  EXPECT_FALSE(bad.task);
  EXPECT_EQ(bad.unreachable_goals, (std::vector<std::string>{"(road y x)", "(= x y)"}));
}

TEST(Grounder, RespectsTheTimeLimit) {
  // 60 objects and a 4-parameter action with no preconditions: 60^4 = 13 million instances.
  std::string prob = "(define (problem p) (:domain big) (:objects";
  for (int i = 0; i < 60; ++i) prob += " o" + std::to_string(i);
  prob += ") (:init) (:goal (done o1 o2 o3 o4)))";
  const char* dom = R"((define (domain big) (:predicates (done ?a ?b ?c ?d))
    (:action mark :parameters (?a ?b ?c ?d) :effect (done ?a ?b ?c ?d))))";
  auto task = std::make_shared<LiftedTask>(parseTask(dom, "d", prob, "p"));
  SearchLimits limits(0.2);
  Grounder g(task);
  g.setLimits(&limits);
  EXPECT_THROW(g.ground(), LimitExceeded);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

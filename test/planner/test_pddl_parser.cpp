// The PDDL reader: every shared benchmark domain and the thesis files parse; names, types and
// the appendix F habits come out as specified; and a catalogue of malformed inputs each gives its
// exact message (file, line, column, what was expected).
#include <gtest/gtest.h>

#include <algorithm>

#include "iropro/planner/pddl_parser.h"
#include "iropro/planner/sexpr.h"
#include "test_util.h"

using namespace iropro::planner;
using iropro::planner::testing::dataPath;
using iropro::planner::testing::readFile;

namespace {

const char* kIpcDomains[] = {"barman-sat14-strips",
                             "blocks",
                             "childsnack-sat14-strips",
                             "depot",
                             "driverlog",
                             "freecell",
                             "gripper",
                             "hanoi",
                             "logistics00",
                             "logistics98",
                             "miconic",
                             "mprime",
                             "rovers",
                             "satellite",
                             "tidybot-sat11-strips",
                             "zenotravel"};

std::vector<std::string> problemsOf(const std::string& domain) {
  // The fixture folders hold domain.pddl, README.md and one to two problems (see its README).
  std::vector<std::string> names;
  const std::string dir = dataPath("ipc/" + domain);
  for (const char* p : {"p1-11-4-15.pddl", "probBLOCKS-4-0.pddl", "probBLOCKS-6-0.pddl", "child-snack_pfile05.pddl",
                        "p01.pddl", "prob01.pddl", "prob03.pddl", "pfile1.pddl", "pfile4.pddl",
                        "probLOGISTICS-4-0.pddl", "s1-0.pddl", "p01-pfile1.pddl"}) {
    std::ifstream f(dir + "/" + p);
    if (f.good()) names.push_back(p);
  }
  return names;
}

const char* kDomain = R"((define (domain d)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types element position object - element cube roof - object)
  (:constants table - position)
  (:predicates (on ?o - object ?e - element) (clear ?e - element))
  (:action move
    :parameters (?o - object ?from ?to - element)
    :precondition (and (on ?o ?from) (clear ?to) (clear ?o) (not (= ?from ?to)))
    :effect (and (on ?o ?to) (not (on ?o ?from)) (clear ?from) (not (clear ?to)))))
)";

/// The error text for a domain, or "" if it parses.
std::string domainError(const std::string& text) {
  try {
    PddlParser().parseDomain(text, "dom.pddl");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

/// The error text for a problem of kDomain (or of `domain`), or "" if it parses.
std::string problemError(const std::string& text, const std::string& domain = kDomain) {
  try {
    PddlParser p;
    auto d = p.parseDomain(domain, "dom.pddl");
    p.parseProblem(d, text, "prob.pddl");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PddlParser, ParsesEverySharedBenchmarkDomainAndItsProblems) {
  int problems = 0;
  for (const char* d : kIpcDomains) {
    const std::string domain = readFile(dataPath(std::string("ipc/") + d + "/domain.pddl"));
    auto dom = PddlParser().parseDomain(domain, d);
    EXPECT_FALSE(dom->actions.empty()) << d;
    EXPECT_FALSE(dom->predicates.empty()) << d;
    auto list = problemsOf(d);
    ASSERT_FALSE(list.empty()) << d;
    for (const std::string& p : list) {
      LiftedTask t = PddlParser().parseProblem(dom, readFile(dataPath(std::string("ipc/") + d + "/" + p)), p);
      EXPECT_FALSE(t.objects.empty()) << d << "/" << p;
      EXPECT_FALSE(t.init.empty()) << d << "/" << p;
      EXPECT_FALSE(t.goal.empty()) << d << "/" << p;
      ++problems;
    }
  }
  EXPECT_EQ(problems, 19);
}

TEST(PddlParser, ReadsTheBenchmarksOddities) {
  // zenotravel writes "(aircraft?a)": '?' starts a variable even without a space.
  auto zeno = PddlParser().parseDomain(readFile(dataPath("ipc/zenotravel/domain.pddl")), "zeno");
  const ActionSchema& refuel = zeno->actions[zeno->findAction("refuel")];
  ASSERT_FALSE(refuel.precondition.empty());
  EXPECT_EQ(zeno->predicates[refuel.precondition[0].predicate].name, "aircraft");
  // logistics00 declares (in ?obj ?obj): a warning, not an error.
  auto log = PddlParser().parseDomain(readFile(dataPath("ipc/logistics00/domain.pddl")), "log");
  ASSERT_EQ(log->warnings.size(), 1u);
  EXPECT_NE(log->warnings[0].find("parameter '?obj' appears twice in predicate 'in'"), std::string::npos);
  // depot's problems say (:domain Depot) for (domain depot): names are case-insensitive.
  LiftedTask depot =
      parseTask(readFile(dataPath("ipc/depot/domain.pddl")), "depot", readFile(dataPath("ipc/depot/p01.pddl")), "p01");
  EXPECT_TRUE(std::none_of(depot.warnings.begin(), depot.warnings.end(),
                           [](const std::string& w) { return w.find("domain") != std::string::npos; }));
  // childsnack has a constant (kitchen) that the problems use.
  LiftedTask snack = parseTask(readFile(dataPath("ipc/childsnack-sat14-strips/domain.pddl")), "snack",
                               readFile(dataPath("ipc/childsnack-sat14-strips/child-snack_pfile05.pddl")), "p05");
  ASSERT_GE(snack.findObject("kitchen"), 0);
  EXPECT_TRUE(snack.objects[snack.findObject("KITCHEN")].is_constant);
}

TEST(PddlParser, ThesisTypesHaveElementAsRootAndObjectBelowIt) {
  LiftedTask t = parseTask(readFile(dataPath("thesis/domain.pddl")), "domain.pddl",
                           readFile(dataPath("thesis/swap.pddl")), "swap.pddl");
  const TypeHierarchy& th = t.domain->types;
  const int element = th.find("element"), position = th.find("position"), object = th.find("object"),
            base = th.find("base"), cube = th.find("cube");
  ASSERT_GE(element, 0);
  EXPECT_EQ(th.parent(element), -1);  // the root
  EXPECT_EQ(th.parent(object), element);
  EXPECT_TRUE(th.isSubtypeOf(base, object));
  EXPECT_TRUE(th.isSubtypeOf(cube, element));
  EXPECT_FALSE(th.isSubtypeOf(position, object));
  EXPECT_FALSE(th.isSubtypeOf(element, object));
  const int obj1 = t.findObject("obj1"), posA = t.findObject("posa");
  EXPECT_TRUE(t.objectIsOf(obj1, object));
  EXPECT_TRUE(t.objectIsOf(obj1, element));
  EXPECT_FALSE(t.objectIsOf(posA, object));
  EXPECT_EQ(t.objects[posA].name, "posA");  // the problem's spelling is kept
}

TEST(PddlParser, TypeListedAsItsOwnParentIsARoot) {
  auto d = PddlParser().parseDomain(R"((define (domain x) (:requirements :typing)
      (:types element position - element object - element)
      (:predicates (p ?x - element)) (:action a :parameters (?x - position) :precondition (p ?x) :effect (not (p ?x)))))",
                                    "x");
  const TypeHierarchy& th = d->types;
  EXPECT_EQ(th.parent(th.find("element")), -1);
  EXPECT_EQ(th.parent(th.find("position")), th.find("element"));
  EXPECT_EQ(th.parent(th.find("object")), th.find("element"));
}

TEST(PddlParser, EitherTypesAndInheritedObjects) {
  const char* dom = R"((define (domain e) (:requirements :typing)
      (:types vehicle - object truck plane - vehicle cargo)
      (:predicates (at ?x - (either vehicle cargo)) (fly ?p - plane))
      (:action go :parameters (?v - (either truck plane)) :precondition (at ?v) :effect (not (at ?v)))))";
  const char* prob = R"((define (problem p) (:domain e)
      (:objects t1 - truck p1 - plane c1 - cargo x - (either truck cargo))
      (:init (at t1) (at p1) (at c1) (fly p1) (at x)) (:goal (and (at c1)))))";
  LiftedTask t = parseTask(dom, "e", prob, "p");
  const TypeHierarchy& th = t.domain->types;
  const ActionSchema& go = t.domain->actions[0];
  ASSERT_EQ(go.param_types[0].size(), 2u);
  EXPECT_TRUE(t.objectFits(t.findObject("t1"), go.param_types[0]));
  EXPECT_TRUE(t.objectFits(t.findObject("p1"), go.param_types[0]));
  EXPECT_FALSE(t.objectFits(t.findObject("c1"), go.param_types[0]));
  EXPECT_TRUE(t.objectIsOf(t.findObject("x"), th.find("truck")));
  EXPECT_TRUE(t.objectIsOf(t.findObject("x"), th.find("cargo")));
  EXPECT_TRUE(t.objectIsOf(t.findObject("x"), th.find("vehicle")));
  EXPECT_TRUE(t.objectIsOf(t.findObject("p1"), th.objectType()));  // object is the universal root here
}

TEST(PddlParser, NamesAreCaseInsensitiveButKeepTheirSpelling) {
  const char* prob = R"((DEFINE (PROBLEM p) (:DOMAIN D)
      (:OBJECTS Box1 - Cube PosA PosB - Position)
      (:INIT (ON box1 posa) (CLEAR POSB) (clear BOX1))
      (:GOAL (AND (On BOX1 posb)))))";
  LiftedTask t = parseTask(kDomain, "d", prob, "p");
  EXPECT_EQ(t.objects[t.findObject("BOX1")].name, "Box1");
  ASSERT_EQ(t.init.size(), 3u);
  EXPECT_EQ(t.atomText(t.init[0]), "(on Box1 PosA)");
  EXPECT_EQ(t.objects[t.findObject("TABLE")].name, "table");
}

TEST(PddlParser, AppendixFHabitsAreAcceptedWithWarnings) {
  LiftedTask t = parseTask(readFile(dataPath("thesis/domain.pddl")), "domain.pddl",
                           readFile(dataPath("thesis/swap.pddl")), "swap.pddl");
  // The bare goal list is read as a conjunction.
  ASSERT_EQ(t.goal.size(), 2u);
  EXPECT_EQ(t.atomText(t.goal[0].atom), "(on obj1 posB)");
  // Negated initial facts are dropped: 24 listed, 2 of them negated.
  EXPECT_EQ(t.init.size(), 22u);
  std::vector<std::string> expected = {
      "domain.pddl:23:1: warning: the domain uses negative preconditions but does not declare :negative-preconditions",
      "swap.pddl:7:15: warning: negated initial fact (not (clear posB)) ignored: under the closed world every fact "
      "not listed in :init is false",
      "swap.pddl:7:33: warning: negated initial fact (not (clear posA)) ignored: under the closed world every fact "
      "not listed in :init is false",
      "swap.pddl:13:8: warning: the goal is a list of facts without (and ...); read as their conjunction"};
  EXPECT_EQ(t.warnings, expected);
}

TEST(PddlParser, FilesWithoutRequirementsAndUntypedObjects) {
  LiftedTask t =
      parseTask(readFile(dataPath("ipc/gripper/domain.pddl")), "g", readFile(dataPath("ipc/gripper/prob01.pddl")), "p");
  EXPECT_TRUE(t.domain->requirements.empty());
  for (const ObjectDecl& o : t.objects) EXPECT_EQ(o.types, std::vector<int>{t.domain->types.objectType()});
  EXPECT_TRUE(t.warnings.empty());
}

// ---------------------------------------------------------------------------------------------
// The catalogue of malformed inputs. Each expected text is the whole message.

struct BadInput {
  const char* what;
  bool is_domain;
  const char* text;
  const char* message;
};

const BadInput kBadInputs[] = {
    // Lexical structure.
    {"unclosed list", true, "(define (domain d)\n  (:predicates (p ?x)\n",
     "dom.pddl:2:3: error: unbalanced '(': this list is never closed (2 ')' missing at the end of the file)"},
    {"section inside another section", true,
     "(define (domain d)\n (:predicates (p ?x))\n (:action a :parameters (?x) :effect (p ?x)\n (:action b :parameters "
     "(?x) "
     ":effect (p ?x)))\n",
     "dom.pddl:4:3: error: unbalanced '(': section ':action' starts inside another list, so a ')' is missing before "
     "it"},
    {"extra closing parenthesis", true, "(define (domain d) (:predicates (p)))\n)",
     "dom.pddl:2:1: error: unbalanced ')': no list is open here"},
    {"text outside any list", true, "domain", "dom.pddl:1:1: error: expected '(' before 'domain'"},
    {"empty file", true, "  ; only a comment\n",
     "dom.pddl:1:1: error: the text is empty: expected (define (domain NAME) ...)"},
    {"two forms", true, "(define (domain d))\n(define (domain e))",
     "dom.pddl:2:1: error: unexpected text after the end of (define (domain ...)): is a '(' missing earlier, or a ')' "
     "too many?"},
    {"problem given as domain", true, "(define (problem p) (:domain d))",
     "dom.pddl:1:10: error: expected (domain NAME), got (problem ...): this looks like a problem, not a domain"},
    // Domain structure.
    {"unsupported requirement", true, "(define (domain d) (:requirements :strips :adl))",
     "dom.pddl:1:43: error: requirement ':adl' is not supported; iropro_ff reads :strips :typing "
     ":negative-preconditions "
     ":equality"},
    {"unknown section", true, "(define (domain d) (:predicate (p)))",
     "dom.pddl:1:21: error: unknown domain section ':predicate'; expected :requirements, :types, :constants, "
     ":predicates "
     "or :action"},
    {"numeric fluents", true, "(define (domain d) (:functions (f)))",
     "dom.pddl:1:21: error: numeric fluents (:functions) are not supported; iropro_ff reads :strips :typing "
     ":negative-preconditions :equality"},
    {"duplicate section", true, "(define (domain d) (:predicates (p))\n (:predicates (q)))",
     "dom.pddl:2:3: error: section ':predicates' appears twice (first at line 1)"},
    {"duplicate type", true, "(define (domain d) (:types a b - object\n a - b))",
     "dom.pddl:2:2: error: type 'a' is declared twice (first at line 1)"},
    {"type cycle", true, "(define (domain d) (:types a - b b - a))",
     "dom.pddl:1:28: error: the type hierarchy has a cycle through type 'a'"},
    {"unknown parent in either", true, "(define (domain d) (:types a) (:predicates (p ?x - (either a zz))))",
     "dom.pddl:1:62: error: unknown type 'zz'"},
    {"unknown type", true, "(define (domain d) (:types a) (:predicates (p ?x - cube)))",
     "dom.pddl:1:52: error: unknown type 'cube'"},
    {"duplicate predicate", true, "(define (domain d) (:predicates (p ?x)\n (P ?y)))",
     "dom.pddl:2:3: error: predicate 'P' is declared twice (first at line 1)"},
    {"duplicate constant", true, "(define (domain d) (:constants a b a))",
     "dom.pddl:1:36: error: constant 'a' is declared twice (first at line 1)"},
    {"predicate parameter without ?", true, "(define (domain d) (:predicates (p x)))",
     "dom.pddl:1:36: error: expected a parameter (a name starting with '?'), got 'x'"},
    {"duplicate action", true,
     "(define (domain d) (:predicates (p))\n (:action a :effect (p))\n (:action A :effect (not (p))))",
     "dom.pddl:3:11: error: action 'A' is declared twice (first at line 2)"},
    {"duplicate parameter", true,
     "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x ?x) :effect (p ?x)))",
     "dom.pddl:2:29: error: in action 'a': parameter '?x' appears twice"},
    {"unknown action field", true, "(define (domain d) (:predicates (p))\n (:action a :pre (p) :effect (p)))",
     "dom.pddl:2:13: error: in action 'a': expected :parameters, :precondition or :effect, got ':pre'"},
    {"unknown predicate", true,
     "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (q ?x) "
     ":effect (p ?x)))",
     "dom.pddl:2:45: error: unknown predicate 'q'"},
    {"unknown variable", true,
     "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (p ?y) "
     ":effect (p ?x)))",
     "dom.pddl:2:47: error: unknown variable '?y' in action 'a' (its parameters: ?x)"},
    {"unknown constant", true,
     "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) :precondition (p "
     "table) :effect (p ?x)))",
     "dom.pddl:2:47: error: unknown constant 'table' (a domain can only name objects declared in its :constants)"},
    {"arity mismatch in precondition", true,
     "(define (domain d) (:predicates (on ?x ?y))\n (:action a :parameters (?x) "
     ":precondition (on ?x) :effect (on ?x ?x)))",
     "dom.pddl:2:44: error: predicate 'on' takes 2 arguments, got 1"},
    {"disjunction", true,
     "(define (domain d) (:predicates (p) (q))\n (:action a :precondition (or (p) (q)) :effect (p)))",
     "dom.pddl:2:28: error: 'or' is not supported: iropro_ff reads STRIPS preconditions, conjunctions of literals "
     "(:strips :typing :negative-preconditions :equality)"},
    {"conditional effect", true, "(define (domain d) (:predicates (p) (q))\n (:action a :effect (when (p) (q))))",
     "dom.pddl:2:22: error: 'when' is not supported: iropro_ff reads STRIPS effects, conjunctions of literals "
     "(:strips :typing :negative-preconditions :equality)"},
    {"equality as effect", true,
     "(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x ?y) :effect (= ?x ?y)))",
     "dom.pddl:2:42: error: an effect cannot be an equality (= ...)"},
    {"negation of a conjunction", true,
     "(define (domain d) (:predicates (p))\n (:action a :precondition (not (and (p))) "
     ":effect (p)))",
     "dom.pddl:2:33: error: only a single atom can be negated: (not (PREDICATE ARGS...))"},
    {"missing and", true, "(define (domain d) (:predicates (p) (q))\n (:action a :precondition ((p) (q)) :effect (p)))",
     "dom.pddl:2:28: error: expected a predicate name, 'and' or 'not' at the start of this precondition list, got a "
     "list: is an 'and' missing?"},
    {"field without value", true, "(define (domain d) (:predicates (p))\n (:action a :effect))",
     "dom.pddl:2:13: error: in action 'a': ':effect' has no value"},
    // Problems.
    {"unknown object", false,
     "(define (problem p) (:domain d) (:objects b - cube)\n (:init (on b posz)) (:goal (clear b)))",
     "prob.pddl:2:15: error: unknown object 'posz' (declare it in :objects)"},
    {"unknown object type", false, "(define (problem p) (:domain d) (:objects b - sphere) (:goal (clear b)))",
     "prob.pddl:1:47: error: unknown type 'sphere'"},
    {"duplicate object", false, "(define (problem p) (:domain d) (:objects b - cube\n b - roof) (:goal (clear b)))",
     "prob.pddl:2:2: error: object 'b' is declared twice (first at line 1)"},
    {"object that clashes with a constant", false,
     "(define (problem p) (:domain d) (:objects table - cube) (:goal (clear table)))",
     "prob.pddl:1:43: error: constant 'table' is declared twice (first at dom.pddl line 4)"},
    {"non-ground init fact", false,
     "(define (problem p) (:domain d) (:objects b - cube)\n (:init (on b ?x)) (:goal (clear b)))",
     "prob.pddl:2:15: error: facts in :init must be ground: '?x' is a variable, expected an object name"},
    {"arity mismatch in init", false,
     "(define (problem p) (:domain d) (:objects b - cube)\n (:init (clear b table)) (:goal (clear b)))",
     "prob.pddl:2:9: error: predicate 'clear' takes 1 argument, got 2"},
    {"unknown predicate in goal", false,
     "(define (problem p) (:domain d) (:objects b - cube)\n (:goal (and (above b table))))",
     "prob.pddl:2:15: error: unknown predicate 'above'"},
    {"wrong type in init", false,
     "(define (problem p) (:domain d) (:objects b - cube)\n (:init (on table b)) (:goal (clear b)))",
     "prob.pddl:2:13: error: object 'table' is a position, but argument 1 of 'on' must be a object"},
    {"equality in init", false,
     "(define (problem p) (:domain d) (:objects b - cube)\n (:init (= b b)) (:goal (clear b)))",
     "prob.pddl:2:9: error: equality (= ...) cannot be stated in :init"},
    {"no goal", false, "(define (problem p) (:domain d) (:objects b - cube)\n (:init (clear b)))",
     "prob.pddl:2:19: error: the problem has no (:goal ...) section"},
    {"empty goal section", false, "(define (problem p) (:domain d) (:goal))",
     "prob.pddl:1:39: error: expected a goal after :goal, such as (and (on obj1 posB))"},
    {"disjunctive goal", false,
     "(define (problem p) (:domain d) (:objects b - cube)\n (:goal (or (clear b) (clear table))))",
     "prob.pddl:2:10: error: 'or' is not supported: a goal is a conjunction of literals (:strips :typing "
     ":negative-preconditions :equality)"},
    {"metric", false, "(define (problem p) (:domain d) (:goal (clear table)) (:metric minimize (total-cost)))",
     "prob.pddl:1:56: error: section ':metric' is not supported; iropro_ff reads :strips :typing "
     ":negative-preconditions :equality"},
    {"domain given as problem", false, "(define (domain d))",
     "prob.pddl:1:10: error: expected (problem NAME), got (domain ...): this looks like a domain, not a problem"},
    {"nested list as argument", false,
     "(define (problem p) (:domain d) (:objects b - cube)\n (:init (clear (b))) (:goal (clear b)))",
     "prob.pddl:2:16: error: expected an object name, got a list starting with 'b'"},
};

TEST(PddlParser, CatalogueOfMalformedInputs) {
  for (const BadInput& b : kBadInputs) {
    SCOPED_TRACE(b.what);
    const std::string got = b.is_domain ? domainError(b.text) : problemError(b.text);
    EXPECT_EQ(got, b.message);
  }
}

TEST(PddlParser, ErrorCarriesItsPosition) {
  try {
    PddlParser().parseDomain("(define (domain d)\n  (:predicates (p ?x - cube)))", "where.pddl");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.source(), "where.pddl");
    EXPECT_EQ(e.pos().line, 2);
    EXPECT_EQ(e.pos().column, 24);
    EXPECT_EQ(e.message(), "unknown type 'cube'");
  }
}

TEST(PddlParser, ActionsWithTooManyLiteralsAreRejected) {
  std::string dom = "(define (domain d) (:predicates (p)) (:action a :precondition (and";
  for (int i = 0; i < 30001; ++i) dom += " (p)";
  dom += ") :effect (p)))";
  EXPECT_EQ(domainError(dom), "dom.pddl:1:38: error: action 'a' has more than 30000 precondition or effect literals");
}

TEST(PddlParser, DeepNestingIsAnErrorNotACrash) {
  std::string deep = "(define (domain d) (:predicates (p)) (:action a :effect ";
  for (int i = 0; i < 100000; ++i) deep += "(and ";
  EXPECT_NE(domainError(deep).find("lists nested deeper than 256 levels"), std::string::npos);
}

TEST(PddlParser, WarnsAboutLiteralsThatCanNeverHoldAndObjectsRepeatingConstants) {
  auto d = PddlParser().parseDomain(R"((define (domain w) (:requirements :typing)
      (:types position cube) (:predicates (on ?c - cube ?p - position))
      (:action a :parameters (?x - position ?y - position) :precondition (on ?x ?y) :effect (not (on ?x ?y)))))",
                                    "w.pddl");
  ASSERT_EQ(d->warnings.size(), 1u);
  EXPECT_EQ(d->warnings[0],
            "w.pddl:3:78: warning: in action 'a': '?x' is a position but argument 1 of 'on' is a cube, so this "
            "literal never holds for it");
  LiftedTask t = parseTask(kDomain, "d",
                           "(define (problem p) (:domain d) (:objects table - position) (:goal (clear table)))", "p");
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find("object 'table' is already a constant of the domain"), std::string::npos);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

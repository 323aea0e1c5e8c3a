// iropro_ff end to end: the thesis problems of appendix F through the command line, the IPC plan
// file (validated), and every exit code (0 plan or empty plan, 1 input error, 2 unsolvable,
// 3 time or memory limit).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "iropro/planner/pddl_parser.h"
#include "test_util.h"

using namespace iropro::planner;
using iropro::planner::testing::dataPath;
using iropro::planner::testing::PlanValidator;
using iropro::planner::testing::readFile;

namespace {

struct CliRun {
  int exit_code = -1;
  std::string out;
};

/// Runs iropro_ff with `args` (already quoted), capturing stdout and stderr.
CliRun ff(const std::string& args) {
  CliRun r;
  const std::string cmd = std::string(IROPRO_FF_PATH) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/iropro-cli-test.XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

std::string thesis(const std::string& name) { return dataPath("thesis/" + name + ".pddl"); }

}  // namespace

TEST_F(CliTest, ThesisProblemsEndToEnd) {
  for (const char* name : {"swap", "blocks-world-task34", "house"}) {
    SCOPED_TRACE(name);
    const std::string plan = path(std::string(name) + ".plan");
    CliRun r = ff("-o " + thesis("domain") + " -f " + thesis(name) + " -t 10 --plan-file " + plan);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("plan found"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("enforced hill-climbing"), std::string::npos);  // progress is shown
    LiftedTask task = parseTask(readFile(thesis("domain")), "d", readFile(thesis(name)), "p");
    const std::string text = readFile(plan);
    auto v = PlanValidator(task).validateText(text);
    EXPECT_TRUE(v.valid) << v.error << "\n" << text;
    EXPECT_GT(v.steps, 0);
    EXPECT_EQ(text.front(), '(');  // IPC format: one (action args...) per line
  }
  EXPECT_EQ(readFile(path("blocks-world-task34.plan")), "(side-pp obj2 posM posB)\n");
}

TEST_F(CliTest, ThesisTaskTwoIsProvedUnsolvable) {
  CliRun r = ff("-o " + thesis("domain") + " -f " + thesis("blocks-world-task2") + " --plan-file " + path("t2.plan"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("unreachable goal: (on obj4 obj3)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("warning: negated initial fact (not (clear posC)) ignored"), std::string::npos);
  EXPECT_FALSE(std::ifstream(path("t2.plan")).good());  // no plan, no plan file
}

TEST_F(CliTest, EmptyPlanExitsZeroWithAnEmptyPlanFile) {
  const std::string p = write("done.pddl", R"((define (problem done) (:domain iRoPro)
    (:objects posA - position obj1 - cube) (:init (on obj1 posA) (clear obj1)) (:goal (and (on obj1 posA)))))");
  CliRun r = ff("-o " + thesis("domain") + " -f " + p + " --plan-file " + path("done.plan"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("the goal already holds"), std::string::npos);
  EXPECT_EQ(readFile(path("done.plan")), "");
}

TEST_F(CliTest, InputErrorsExitOne) {
  const std::string bad =
      write("bad.pddl", "(define (problem b) (:domain iRoPro)\n  (:objects x - sphere) (:goal (clear x)))");
  CliRun r = ff("-o " + thesis("domain") + " -f " + bad);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find(bad + ":2:17: error: unknown type 'sphere'"), std::string::npos) << r.out;
  r = ff("-o " + thesis("domain") + " -f " + path("missing.pddl"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("cannot read " + path("missing.pddl")), std::string::npos) << r.out;
  r = ff("-o " + thesis("domain"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("usage: iropro_ff"), std::string::npos);
  r = ff("-o " + thesis("domain") + " -f " + thesis("swap") + " -t soon");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("-t needs a number of seconds, got soon"), std::string::npos);
}

TEST_F(CliTest, SearchesByName) {
  // Every named configuration solves the house (validated); the outcome line names the search.
  const std::string domain = thesis("domain"), problem = thesis("house");
  LiftedTask task = parseTask(readFile(domain), domain, readFile(problem), problem);
  const std::pair<const char*, const char*> cases[] = {{"ff", "by enforced hill-climbing"},
                                                       {"gbfs", "by greedy best-first search"},
                                                       {"lama", "by lazy greedy search on h_FF + landmark count"},
                                                       {"bfws", "by best-first width search"},
                                                       {"lama+bfws", "(in turns with "},
                                                       {"ehc-lama+bfws", "by enforced hill-climbing"},
                                                       {"ehc-bfws", "by enforced hill-climbing"}};
  for (const auto& [name, by] : cases) {
    SCOPED_TRACE(name);
    CliRun r = ff("-q -o " + domain + " -f " + problem + " --search " + name + " --plan-file " + path("p"));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find(by), std::string::npos) << r.out;
    std::vector<PlanStep> steps;
    std::ifstream in(path("p"));
    for (std::string line; std::getline(in, line);) {
      std::istringstream words(line.substr(1, line.size() - 2));
      PlanStep s;
      words >> s.action;
      for (std::string a; words >> a;) s.args.push_back(a);
      steps.push_back(s);
    }
    EXPECT_FALSE(steps.empty());
    EXPECT_TRUE(PlanValidator(task).validate(steps).valid);
  }
  CliRun r = ff("-q -o " + domain + " -f " + problem + " --search fastest");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--search needs ff, gbfs, lama, bfws, lama+bfws, or ehc- before one of the last three, got "
                       "'fastest'"),
            std::string::npos)
      << r.out;
  r = ff("-q -o " + domain + " -f " + problem + " --complete ehc-lama");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--complete needs gbfs, lama, bfws or lama+bfws, got 'ehc-lama'"), std::string::npos) << r.out;
  r = ff("-q -o " + domain + " -f " + problem + " --width-share 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--width-share needs a positive number"), std::string::npos) << r.out;
  r = ff("-q -o " + domain + " -f " + problem + " --width-prune 3");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--width-prune needs 0, 1 or 2"), std::string::npos) << r.out;
}

TEST_F(CliTest, OptimalModeAndItsFallback) {
  // The house in its shortest form, said so on the outcome line; the plan file validates.
  CliRun r = ff("-o " + thesis("domain") + " -f " + thesis("house") + " --optimal -q --plan-file " + path("h.plan"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("by A* with LM-cut (proved shortest)"), std::string::npos) << r.out;
  LiftedTask task = parseTask(readFile(thesis("domain")), "d", readFile(thesis("house")), "p");
  auto v = PlanValidator(task).validateText(readFile(path("h.plan")));
  EXPECT_TRUE(v.valid) << v.error;
  r = ff("-o " + thesis("domain") + " -f " + thesis("house") + " --optimal --optimal-heuristic hmax -q");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("by A* with h_max (proved shortest)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plan found: " + std::to_string(v.steps) + " steps"), std::string::npos) << r.out;

  // Gripper with 40 balls: A* cannot finish in 0.05 s; the satisficing plan comes with a warning.
  std::string g = "(define (problem g) (:domain gripper-strips) (:objects rooma roomb left right";
  for (int i = 1; i <= 40; ++i) g += " ball" + std::to_string(i);
  g += ") (:init (room rooma) (room roomb) (gripper left) (gripper right) (at-robby rooma) (free left) (free right)";
  for (int i = 1; i <= 40; ++i) g += " (ball ball" + std::to_string(i) + ") (at ball" + std::to_string(i) + " rooma)";
  g += ") (:goal (and";
  for (int i = 1; i <= 40; ++i) g += " (at ball" + std::to_string(i) + " roomb)";
  g += ")))";
  r = ff("-o " + dataPath("ipc/gripper/domain.pddl") + " -f " + write("g40.pddl", g) +
         " -t 20 --optimal --optimal-time 0.05 -q --plan-file " + path("g.plan"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("warning: no shortest plan proved"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("proved shortest)"), std::string::npos) << r.out;
  EXPECT_FALSE(readFile(path("g.plan")).empty());

  r = ff("-o " + thesis("domain") + " -f " + thesis("swap") + " --optimal --optimal-time later");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--optimal-time needs a number of seconds"), std::string::npos) << r.out;
  r = ff("-o " + thesis("domain") + " -f " + thesis("swap") + " --optimal-heuristic blind");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--optimal-heuristic needs lmcut or hmax, got 'blind'"), std::string::npos) << r.out;
}

TEST_F(CliTest, LimitsExitThree) {
  // Hanoi with 18 discs needs 262143 moves: no chance in 0.3 s.
  std::string p = "(define (problem h) (:domain hanoi) (:objects p1 p2 p3";
  const int n = 18;
  for (int i = 1; i <= n; ++i) p += " d" + std::to_string(i);
  p += ") (:init";
  for (int i = 1; i <= n; ++i)
    for (const char* peg : {"p1", "p2", "p3"}) p += " (smaller " + std::string(peg) + " d" + std::to_string(i) + ")";
  for (int i = 1; i <= n; ++i)
    for (int j = i + 1; j <= n; ++j) p += " (smaller d" + std::to_string(j) + " d" + std::to_string(i) + ")";
  p += " (clear p2) (clear p3) (clear d1)";
  for (int i = 1; i < n; ++i) p += " (on d" + std::to_string(i) + " d" + std::to_string(i + 1) + ")";
  p += " (on d" + std::to_string(n) + " p1)) (:goal (and (on d" + std::to_string(n) + " p3))))";
  const std::string hanoi = write("hanoi.pddl", p);
  CliRun r = ff("-o " + dataPath("ipc/hanoi/domain.pddl") + " -f " + hanoi + " -t 0.3");
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("time limit of 0.3 s reached"), std::string::npos) << r.out;
  // 24 lights and two doors for one key: unsolvable, 16 million states to see first; 8 MB is
  // soon used up.
  std::string q = "(define (problem ld) (:domain doors) (:objects";
  for (int i = 0; i < 24; ++i) q += " l" + std::to_string(i);
  q += " d1 d2) (:init (key) (door d1) (door d2)";
  for (int i = 0; i < 24; ++i) q += " (light l" + std::to_string(i) + ")";
  q += ") (:goal (and (open d1) (open d2)";
  for (int i = 0; i < 24; ++i) q += " (on l" + std::to_string(i) + ")";
  q += ")))";
  const std::string doors = write("doors.pddl", R"((define (domain doors) (:requirements :strips)
    (:predicates (key) (door ?d) (open ?d) (light ?l) (on ?l))
    (:action unlock :parameters (?d) :precondition (and (key) (door ?d)) :effect (and (open ?d) (not (key))))
    (:action switch-on :parameters (?l) :precondition (light ?l) :effect (on ?l))
    (:action switch-off :parameters (?l) :precondition (on ?l) :effect (not (on ?l)))))");
  r = ff("-o " + doors + " -f " + write("ld.pddl", q) + " -t 60 -m 8");
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("memory limit"), std::string::npos) << r.out;
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

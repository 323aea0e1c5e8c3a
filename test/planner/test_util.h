#pragma once
// Helpers shared by the planner's gtests: file access to test/data, and solving with every plan
// checked by the independent validator.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "iropro/planner/grounder.h"
#include "iropro/planner/pddl_parser.h"
#include "iropro/planner/planner.h"
#include "plan_validator.h"

namespace iropro {
namespace planner {
namespace testing {

inline std::string dataPath(const std::string& rel) { return std::string(IROPRO_TEST_DATA) + "/" + rel; }

inline std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  EXPECT_TRUE(f.good()) << "cannot read " << path;
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Solves domain + problem text; a returned plan is validated against the same texts.
inline PlannerResult solveChecked(const std::string& domain, const std::string& problem, PlannerOptions opt = {}) {
  PlannerResult r = Planner(opt).solve(domain, "domain", problem, "problem");
  if (r.outcome == PlanOutcome::kPlanFound || r.outcome == PlanOutcome::kEmptyPlan) {
    LiftedTask task = parseTask(domain, "domain", problem, "problem");
    Validation v = PlanValidator(task).validate(r.steps);
    EXPECT_TRUE(v.valid) << v.error;
  }
  return r;
}

inline PlannerResult solveFiles(const std::string& domain_rel, const std::string& problem_rel,
                                PlannerOptions opt = {}) {
  return solveChecked(readFile(dataPath(domain_rel)), readFile(dataPath(problem_rel)), opt);
}

// A task grounded from PDDL texts; the lifted task is kept alive beside the ground one, which
// refers to it.
struct Grounded {
  std::shared_ptr<LiftedTask> lifted;
  std::shared_ptr<const GroundTask> task;
};

inline Grounded groundTexts(const std::string& domain, const std::string& problem) {
  Grounded g;
  g.lifted = std::make_shared<LiftedTask>(parseTask(domain, "domain", problem, "problem"));
  g.task = Grounder(g.lifted).ground().task;
  return g;
}

}  // namespace testing
}  // namespace planner
}  // namespace iropro

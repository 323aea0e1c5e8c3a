#pragma once
// An independent check of plans: it shares only the parser with the planner, and applies each
// step to a plain set of ground atoms with the PDDL semantics written out directly (types of the
// arguments, positive, negative and equality preconditions, deletes before adds, then the goal).
// Every planner test validates its plans with it; bench/planner.py uses it through
// iropro_validate_plan.
#include <set>
#include <string>
#include <vector>

#include "iropro/planner/lifted_task.h"
#include "iropro/planner/planner.h"

namespace iropro {
namespace planner {
namespace testing {

struct Validation {
  bool valid = false;
  std::string error;  ///< what failed and at which step
  int steps = 0;      ///< steps applied before the verdict
};

class PlanValidator {
 public:
  explicit PlanValidator(const LiftedTask& task) : task_(task) {}

  Validation validate(const std::vector<PlanStep>& plan) const;
  /// An IPC plan text: one "(action args...)" per line; ';' comments and blank lines allowed.
  Validation validateText(const std::string& plan_text) const;

 private:
  using Atom = std::vector<int>;  // predicate, args...
  const LiftedTask& task_;
};

}  // namespace testing
}  // namespace planner
}  // namespace iropro

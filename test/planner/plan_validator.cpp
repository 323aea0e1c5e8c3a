#include "plan_validator.h"

#include <sstream>

#include "iropro/planner/sexpr.h"

namespace iropro {
namespace planner {
namespace testing {

Validation PlanValidator::validate(const std::vector<PlanStep>& plan) const {
  Validation v;
  const Domain& d = *task_.domain;
  std::set<Atom> state;
  for (const GroundAtom& g : task_.init) {
    Atom a{g.predicate};
    a.insert(a.end(), g.args.begin(), g.args.end());
    state.insert(a);
  }
  auto fail = [&](size_t i, const std::string& what) {
    v.valid = false;
    v.error = "step " + std::to_string(i) + " " + plan[i].pddl() + ": " + what;
    return v;
  };
  for (size_t i = 0; i < plan.size(); ++i) {
    const PlanStep& step = plan[i];
    const int s = d.findAction(step.action);
    if (s < 0) return fail(i, "no action named " + step.action);
    const ActionSchema& a = d.actions[s];
    if (int(step.args.size()) != a.numParams())
      return fail(i, a.name + " takes " + std::to_string(a.numParams()) + " arguments");
    std::vector<int> args;
    for (size_t k = 0; k < step.args.size(); ++k) {
      const int o = task_.findObject(step.args[k]);
      if (o < 0) return fail(i, "no object named " + step.args[k]);
      if (!task_.objectFits(o, a.param_types[k]))
        return fail(i, step.args[k] + " is not a " + d.types.describe(a.param_types[k]));
      args.push_back(o);
    }
    auto ground = [&](const LiftedLiteral& l) {
      Atom x{l.predicate};
      for (const Term& t : l.args) x.push_back(t.is_variable ? args[t.index] : t.index);
      return x;
    };
    for (const LiftedLiteral& l : a.precondition) {
      Atom x = ground(l);
      bool holds = l.isEquality() ? x[1] == x[2] : state.count(x) > 0;
      if (holds == l.negated) return fail(i, "precondition " + task_.literalText(l, a) + " does not hold");
    }
    std::vector<Atom> adds, dels;
    for (const LiftedLiteral& l : a.effect) (l.negated ? dels : adds).push_back(ground(l));
    for (const Atom& x : dels) state.erase(x);
    for (const Atom& x : adds) state.insert(x);
    v.steps = int(i) + 1;
  }
  for (const GroundLiteral& g : task_.goal) {
    bool holds;
    if (g.atom.predicate < 0) {
      holds = g.atom.args[0] == g.atom.args[1];
    } else {
      Atom x{g.atom.predicate};
      x.insert(x.end(), g.atom.args.begin(), g.atom.args.end());
      holds = state.count(x) > 0;
    }
    if (holds == g.negated) {
      v.valid = false;
      v.error = "the goal " + std::string(g.negated ? "(not " : "") + task_.atomText(g.atom) + (g.negated ? ")" : "") +
                " does not hold after the plan";
      return v;
    }
  }
  v.valid = true;
  return v;
}

Validation PlanValidator::validateText(const std::string& plan_text) const {
  std::vector<PlanStep> plan;
  std::vector<SExpr> forms;
  try {
    forms = readSExprs(plan_text, "plan");
  } catch (const ParseError& e) {
    Validation v;
    v.error = e.what();
    return v;
  }
  for (const SExpr& f : forms) {
    if (!f.is_list || f.items.empty()) {
      Validation v;
      v.error = "plan line " + std::to_string(f.pos.line) + " is not (action args...)";
      return v;
    }
    PlanStep s;
    for (size_t k = 0; k < f.items.size(); ++k) {
      if (f.items[k].is_list) {
        Validation v;
        v.error = "plan line " + std::to_string(f.pos.line) + " has a nested list";
        return v;
      }
      if (k == 0) s.action = std::string(f.items[k].atom);
      else s.args.emplace_back(f.items[k].atom);
    }
    plan.push_back(std::move(s));
  }
  return validate(plan);
}

}  // namespace testing
}  // namespace planner
}  // namespace iropro

#include "iropro/planner/ground_task.h"

namespace iropro {
namespace planner {

std::string GroundTask::factText(int fact) const {
  std::string s = "(" + lifted->domain->predicates[fact_predicate[fact]].name;
  for (int o : fact_args[fact]) s += " " + lifted->objects[o].name;
  s += ")";
  return fact_negated[fact] ? "(not " + s + ")" : s;
}

std::string GroundTask::operatorText(int op) const {
  std::string s = "(" + operatorName(op);
  for (int o : op_args[op]) s += " " + lifted->objects[o].name;
  return s + ")";
}

std::vector<std::string> GroundTask::operatorArguments(int op) const {
  std::vector<std::string> out;
  for (int o : op_args[op]) out.push_back(lifted->objects[o].name);
  return out;
}

}  // namespace planner
}  // namespace iropro

#include "iropro/planner/ground_task.h"

namespace iropro {
namespace planner {

IdLists invertIdLists(const IdLists& lists, int num_items) {
  IdLists out;
  out.start.assign(size_t(num_items) + 1, 0);
  const int n = lists.size();
  for (int o = 0; o < n; ++o)
    for (int f : lists[o]) ++out.start[size_t(f) + 1];
  for (int f = 0; f < num_items; ++f) out.start[size_t(f) + 1] += out.start[size_t(f)];
  out.data.assign(size_t(out.start[size_t(num_items)]), 0);
  std::vector<int> fill(out.start.begin(), out.start.end() - 1);
  for (int o = 0; o < n; ++o)
    for (int f : lists[o]) out.data[size_t(fill[size_t(f)]++)] = o;
  return out;
}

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

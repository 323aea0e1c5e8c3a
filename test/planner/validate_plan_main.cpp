// iropro_validate_plan DOMAIN PROBLEM PLAN: prints "valid (N steps)" and exits 0, or prints what
// failed and exits 1 (2 for unreadable input). bench/planner.py checks every plan with it.
#include <fstream>
#include <iostream>
#include <sstream>

#include "iropro/planner/pddl_parser.h"
#include "plan_validator.h"

using namespace iropro::planner;

static bool slurp(const char* path, std::string& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  return true;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: iropro_validate_plan DOMAIN PROBLEM PLAN\n";
    return 2;
  }
  std::string d, p, plan;
  if (!slurp(argv[1], d) || !slurp(argv[2], p) || !slurp(argv[3], plan)) {
    std::cerr << "cannot read the input files\n";
    return 2;
  }
  try {
    LiftedTask task = parseTask(d, argv[1], p, argv[2]);
    testing::Validation v = testing::PlanValidator(task).validateText(plan);
    if (!v.valid) {
      std::cout << "invalid: " << v.error << "\n";
      return 1;
    }
    std::cout << "valid (" << v.steps << " steps)\n";
    return 0;
  } catch (const ParseError& e) {
    std::cout << e.what() << "\n";
    return 2;
  }
}

#pragma once
// Which operators apply in a state. Each operator watches one of its preconditions (the one used by
// the fewest operators, which tends to be the most specific, e.g. "package p is at l" rather than
// "truck t is at l") and is only tested when that fact is true.
#include <vector>

#include "iropro/planner/ground_task.h"
#include "iropro/planner/state_registry.h"

namespace iropro {
namespace planner {

class SuccessorGenerator {
 public:
  explicit SuccessorGenerator(const GroundTask& task);
  /// Appends the operators applicable in `state` to `out` (cleared first), in operator order per
  /// watched fact.
  void applicableOperators(const StateWord* state, std::vector<int>& out) const;

 private:
  const GroundTask& task_;
  int words_;
  IdLists watch_;            // fact -> operators watching it
  std::vector<int> no_pre_;  // operators without preconditions
};

}  // namespace planner
}  // namespace iropro

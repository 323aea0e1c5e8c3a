#pragma once
// The grounded task in the compact form the search works on: facts are 0..numFacts()-1,
// operators 0..numOperators()-1 with precondition/add/delete lists stored back to back (one array
// per kind, no per-operator allocation). Every precondition is positive: a negative precondition
// (not p) is compiled into a complementary fact "not p" that the operators keep up to date.
// Deletes never contain an added fact (delete-then-add: the add wins).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "iropro/planner/lifted_task.h"

namespace iropro {
namespace planner {

/// A view of consecutive ints in one of the task's arrays.
class IdRange {
 public:
  IdRange(const int* b, const int* e) : b_(b), e_(e) {}
  const int* begin() const { return b_; }
  const int* end() const { return e_; }
  int size() const { return int(e_ - b_); }
  bool empty() const { return b_ == e_; }
  int operator[](int i) const { return b_[i]; }

 private:
  const int* b_;
  const int* e_;
};

/// Flat lists of int lists: list i is data[start[i] .. start[i+1]).
struct IdLists {
  std::vector<int> start{0};
  std::vector<int> data;
  IdRange operator[](int i) const { return IdRange(data.data() + start[i], data.data() + start[i + 1]); }
  int size() const { return int(start.size()) - 1; }
  void add(const std::vector<int>& list) { add(list.data(), list.data() + list.size()); }
  void add(const int* b, const int* e) {
    for (const int* p = b; p != e; ++p) data.push_back(*p);
    start.push_back(int(data.size()));
  }
  void reserve(size_t lists, size_t items) {
    start.reserve(lists + 1);
    data.reserve(items);
  }
};

/// The transpose of `lists` (list o holds items < num_items): list i of the result holds, in
/// increasing order, every o whose list holds i. The heuristics and the landmark graph all need
/// "which operators add / need fact f" from the task's "which facts operator o adds / needs".
IdLists invertIdLists(const IdLists& lists, int num_items);

class GroundTask {
 public:
  int numFacts() const { return int(fact_predicate.size()); }
  int numOperators() const { return pre.size(); }
  IdRange preconditions(int op) const { return pre[op]; }
  IdRange adds(int op) const { return add[op]; }
  IdRange deletes(int op) const { return del[op]; }
  const std::vector<int>& initialFacts() const { return init; }
  const std::vector<int>& goalFacts() const { return goal; }

  /// "(on obj1 posA)" or "(not (clear posA))" for a complementary fact.
  std::string factText(int fact) const;
  /// "(move-grip obj1 posA posB)" with the declared spelling of the names.
  std::string operatorText(int op) const;
  const std::string& operatorName(int op) const { return lifted->domain->actions[op_schema[op]].name; }
  std::vector<std::string> operatorArguments(int op) const;
  const LiftedTask& liftedTask() const { return *lifted; }

  // The data, filled by the Grounder (plain arrays: the hot loops index them directly).
  std::shared_ptr<const LiftedTask> lifted;
  std::vector<int> fact_predicate;  ///< predicate of the underlying atom
  std::vector<char> fact_negated;   ///< 1 for a complementary "not p" fact
  IdLists fact_args;                ///< object ids
  std::vector<int> op_schema;
  IdLists op_args;
  IdLists pre, add, del;
  std::vector<int> init;  ///< facts true in the initial state
  std::vector<int> goal;  ///< facts that must be true at the end
};

}  // namespace planner
}  // namespace iropro

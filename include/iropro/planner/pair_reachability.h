#pragma once
// h^2 reachability: which pairs of facts can be true at the same time in some reachable state, as
// far as a relaxation that tracks pairs (not whole states) can tell. A pair it never reaches is a
// mutex: the two facts never hold together (a block cannot be both held and under another
// block). Rows are bitsets, so an operator's contribution is a few word-wise ANDs and ORs.
#include <cstdint>
#include <vector>

#include "iropro/planner/ground_task.h"
#include "iropro/planner/search_limits.h"

namespace iropro {
namespace planner {

class PairReachability {
 public:
  explicit PairReachability(const GroundTask& task, SearchLimits* limits = nullptr);

  /// p and q can hold together (p == q: p is reachable at all).
  bool together(int p, int q) const { return (row(p)[q >> 6] >> (q & 63)) & 1u; }
  /// The facts that can hold together with p, as a bitset of words().
  const uint64_t* row(int p) const { return bits_.data() + size_t(p) * size_t(words_); }
  int words() const { return words_; }
  /// Rough cost of building the table for `task` (word operations), to decide whether to.
  static double estimatedWork(const GroundTask& task);

 private:
  uint64_t* row(int p) { return bits_.data() + size_t(p) * size_t(words_); }
  bool set(int p, int q);

  int num_facts_;
  int words_;
  std::vector<uint64_t> bits_;
};

}  // namespace planner
}  // namespace iropro

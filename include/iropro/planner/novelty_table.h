#pragma once
// The novelty of a state (Lipovetzky and Geffner's width measure): among the states seen before
// it in the same partition, 1 when it makes true a fact none of them had, 2 when it holds a pair
// of facts none of them held together, otherwise 3 (standing for "more than 2"). Partitions are
// what the search says they are (BFWS: the number of open goals and of relaxed-plan facts
// achieved), so a state is measured only against states that look equally advanced.
//
// Each partition keeps a bitset of facts and, for width 2, a triangular bitset of fact pairs,
// allocated the first time the partition is seen. Pair tables stop being allocated once they
// would hold more than setPairBudget() bytes in all; later partitions then tell 1 from "more".
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace iropro {
namespace planner {

class NoveltyTable {
 public:
  static constexpr int kMaxWidth = 3;  ///< the value of a state that is not novel up to width 2

  explicit NoveltyTable(int num_facts);

  /// Highest width tracked: 1 or 2 (default 2).
  void setMaxWidth(int width) { max_width_ = width; }
  /// Bytes that pair tables may hold in all (default 256 MB).
  void setPairBudget(size_t bytes) { pair_budget_ = bytes; }

  /// The novelty of a state with these true facts (ascending) in `partition`; records its facts
  /// and pairs when `record` (otherwise the table is left as it was). When `new_facts` is not
  /// null the state's parent was recorded in the same partition, and only tuples with one of
  /// `new_facts` (a subset of `facts`) can be new.
  int evaluate(uint64_t partition, const std::vector<int>& facts, const std::vector<int>* new_facts = nullptr,
               bool record = true);

  size_t partitions() const { return tables_.size(); }
  size_t bytes() const { return bytes_; }
  /// Facts and pairs looked at so far (see Heuristic::work).
  uint64_t work() const { return work_; }

 private:
  struct Tables {
    std::vector<uint64_t> facts;
    std::vector<uint64_t> pairs;  // bit j*(j-1)/2 + i for facts i < j; empty: not tracked
  };
  /// Sets bit `i`; true when it was clear.
  static bool mark(std::vector<uint64_t>& bits, size_t i) {
    uint64_t& w = bits[i >> 6];
    const uint64_t b = uint64_t(1) << (i & 63);
    if (w & b) return false;
    w |= b;
    return true;
  }
  static bool test(const std::vector<uint64_t>& bits, size_t i) { return (bits[i >> 6] >> (i & 63)) & 1u; }
  static size_t pairIndex(int i, int j) { return size_t(j) * size_t(j - 1) / 2 + size_t(i); }  // i < j

  int num_facts_;
  int max_width_ = 2;
  size_t pair_budget_ = size_t(256) << 20;
  size_t bytes_ = 0;
  uint64_t work_ = 0;
  std::unordered_map<uint64_t, Tables> tables_;
};

}  // namespace planner
}  // namespace iropro

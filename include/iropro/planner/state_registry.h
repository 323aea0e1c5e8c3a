#pragma once
// States as packed fact bitsets, and a hash set that gives each distinct state a dense id. States
// live in fixed-size blocks (no reallocation copies as the set grows); the table keeps a 32-bit
// hash beside each id so that most mismatches are rejected without touching the state.
#include <cstdint>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include "iropro/planner/ground_task.h"

namespace iropro {
namespace planner {

using StateWord = uint64_t;

inline bool testFact(const StateWord* s, int f) { return (s[f >> 6] >> (f & 63)) & 1u; }
inline void setFact(StateWord* s, int f) { s[f >> 6] |= StateWord(1) << (f & 63); }
inline void clearFact(StateWord* s, int f) { s[f >> 6] &= ~(StateWord(1) << (f & 63)); }

inline int stateWords(int num_facts) { return (num_facts + 63) / 64; }

/// `out` = the successor of `s` under `op`: deletes first, then adds (an add wins over a delete).
inline void applyOperator(const GroundTask& task, int op, const StateWord* s, StateWord* out, int words) {
  std::memcpy(out, s, sizeof(StateWord) * size_t(words));
  for (int f : task.deletes(op)) clearFact(out, f);
  for (int f : task.adds(op)) setFact(out, f);
}

inline bool isApplicable(const GroundTask& task, int op, const StateWord* s) {
  for (int f : task.preconditions(op))
    if (!testFact(s, f)) return false;
  return true;
}

inline bool satisfiesGoal(const GroundTask& task, const StateWord* s) {
  for (int f : task.goalFacts())
    if (!testFact(s, f)) return false;
  return true;
}

/// The initial state of `task` as a bitset.
std::vector<StateWord> initialState(const GroundTask& task);

class StateRegistry {
 public:
  explicit StateRegistry(int num_facts);

  int words() const { return words_; }
  uint32_t size() const { return count_; }
  const StateWord* get(uint32_t id) const {
    return blocks_[id >> kBlockShift].get() + size_t(id & kBlockMask) * size_t(words_);
  }
  /// The id of `state`, inserting a copy if it is new; second = true when inserted.
  std::pair<uint32_t, bool> insert(const StateWord* state);
  /// Whether `state` has an id already (nothing is inserted).
  bool contains(const StateWord* state) const;
  /// Forgets every state (keeps the memory for reuse).
  void clear();
  /// Bytes held, for progress reports.
  size_t bytes() const;

 private:
  static constexpr int kBlockShift = 14;  // 16384 states per block
  static constexpr uint32_t kBlockMask = (1u << kBlockShift) - 1;

  static uint32_t hashState(const StateWord* s, int words) {
    uint64_t h = 0x243f6a8885a308d3ull;
    for (int i = 0; i < words; ++i) {
      h ^= s[i];
      h *= 0x9fb21c651e98df25ull;
      h ^= h >> 32;
    }
    return uint32_t(h) ^ uint32_t(h >> 32);
  }
  StateWord* slotFor(uint32_t id);
  void grow();

  int words_;
  uint32_t count_ = 0;
  std::vector<std::unique_ptr<StateWord[]>> blocks_;
  std::vector<uint32_t> hashes_;  // per id
  std::vector<uint32_t> table_;   // id + 1, 0 = empty
};

}  // namespace planner
}  // namespace iropro

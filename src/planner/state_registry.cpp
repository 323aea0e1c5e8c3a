#include "iropro/planner/state_registry.h"

namespace iropro {
namespace planner {

std::vector<StateWord> initialState(const GroundTask& task) {
  std::vector<StateWord> s(size_t(std::max(1, stateWords(task.numFacts()))), 0);
  for (int f : task.initialFacts()) setFact(s.data(), f);
  return s;
}

StateRegistry::StateRegistry(int num_facts) : words_(std::max(1, stateWords(num_facts))) { table_.assign(1024, 0); }

StateWord* StateRegistry::slotFor(uint32_t id) {
  const size_t block = id >> kBlockShift;
  if (block >= blocks_.size()) blocks_.emplace_back(new StateWord[size_t(kBlockMask + 1) * size_t(words_)]);
  return blocks_[block].get() + size_t(id & kBlockMask) * size_t(words_);
}

std::pair<uint32_t, bool> StateRegistry::insert(const StateWord* state) {
  if ((size_t(count_) + 1) * 10 > table_.size() * 7) grow();
  const uint32_t h = hashState(state, words_);
  const size_t mask = table_.size() - 1;
  size_t i = h & mask;
  for (;; i = (i + 1) & mask) {
    const uint32_t e = table_[i];
    if (e == 0) break;
    const uint32_t id = e - 1;
    if (hashes_[id] == h && std::memcmp(get(id), state, sizeof(StateWord) * size_t(words_)) == 0) return {id, false};
  }
  const uint32_t id = count_++;
  std::memcpy(slotFor(id), state, sizeof(StateWord) * size_t(words_));
  hashes_.push_back(h);
  table_[i] = id + 1;
  return {id, true};
}

bool StateRegistry::contains(const StateWord* state) const {
  const uint32_t h = hashState(state, words_);
  const size_t mask = table_.size() - 1;
  for (size_t i = h & mask;; i = (i + 1) & mask) {
    const uint32_t e = table_[i];
    if (e == 0) return false;
    const uint32_t id = e - 1;
    if (hashes_[id] == h && std::memcmp(get(id), state, sizeof(StateWord) * size_t(words_)) == 0) return true;
  }
}

void StateRegistry::grow() {
  std::vector<uint32_t> bigger(table_.size() * 2, 0);
  const size_t mask = bigger.size() - 1;
  for (uint32_t id = 0; id < count_; ++id) {
    size_t i = hashes_[id] & mask;
    while (bigger[i] != 0) i = (i + 1) & mask;
    bigger[i] = id + 1;
  }
  table_.swap(bigger);
}

void StateRegistry::clear() {
  count_ = 0;
  hashes_.clear();
  std::fill(table_.begin(), table_.end(), 0u);
}

size_t StateRegistry::bytes() const {
  return blocks_.size() * size_t(kBlockMask + 1) * size_t(words_) * sizeof(StateWord) +
         hashes_.capacity() * sizeof(uint32_t) + table_.capacity() * sizeof(uint32_t);
}

}  // namespace planner
}  // namespace iropro

#pragma once
// Interns short int tuples (ground atoms as [predicate, args...], ground actions as
// [schema, args...]) into dense ids: one flat array for the data, open addressing for the lookup.
#include <cstdint>
#include <utility>
#include <vector>

namespace iropro {
namespace planner {

class TupleInterner {
 public:
  TupleInterner() { slots_.assign(1024, -1); }

  int size() const { return int(start_.size()) - 1; }
  const int* get(int id) const { return data_.data() + start_[id]; }
  int length(int id) const { return int(start_[id + 1] - start_[id]); }

  int find(const int* key, int len) const {
    const uint64_t h = hash(key, len);
    const size_t mask = slots_.size() - 1;
    for (size_t i = h & mask;; i = (i + 1) & mask) {
      const int id = slots_[i];
      if (id < 0) return -1;
      if (hashes_[id] == uint32_t(h) && equal(id, key, len)) return id;
    }
  }

  /// (id, true) when the tuple is new.
  std::pair<int, bool> insert(const int* key, int len) {
    if (size_t(size() + 1) * 2 > slots_.size()) grow();
    const uint64_t h = hash(key, len);
    const size_t mask = slots_.size() - 1;
    size_t i = h & mask;
    for (;; i = (i + 1) & mask) {
      const int id = slots_[i];
      if (id < 0) break;
      if (hashes_[id] == uint32_t(h) && equal(id, key, len)) return {id, false};
    }
    const int id = size();
    slots_[i] = id;
    hashes_.push_back(uint32_t(h));
    data_.insert(data_.end(), key, key + len);
    start_.push_back(uint32_t(data_.size()));
    return {id, true};
  }

 private:
  static uint64_t hash(const int* key, int len) {
    uint64_t h = 0x9e3779b97f4a7c15ull ^ uint64_t(len);
    for (int i = 0; i < len; ++i) {
      h ^= uint64_t(uint32_t(key[i])) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      h *= 0xff51afd7ed558ccdull;
    }
    return h ^ (h >> 29);
  }
  bool equal(int id, const int* key, int len) const {
    if (length(id) != len) return false;
    const int* d = get(id);
    for (int i = 0; i < len; ++i)
      if (d[i] != key[i]) return false;
    return true;
  }
  void grow() {
    std::vector<int> bigger(slots_.size() * 2, -1);
    const size_t mask = bigger.size() - 1;
    for (int id = 0; id < size(); ++id) {
      size_t i = hash(get(id), length(id)) & mask;
      while (bigger[i] >= 0) i = (i + 1) & mask;
      bigger[i] = id;
    }
    slots_.swap(bigger);
  }

  std::vector<int> data_;
  std::vector<uint32_t> start_{0};
  std::vector<uint32_t> hashes_;
  std::vector<int> slots_;
};

}  // namespace planner
}  // namespace iropro

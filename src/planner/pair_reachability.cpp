#include "iropro/planner/pair_reachability.h"

#include <algorithm>

namespace iropro {
namespace planner {

double PairReachability::estimatedWork(const GroundTask& task) {
  // About 20 sweeps over the operators, each touching a few rows per operator.
  return 20.0 * double(task.numOperators()) * double((task.numFacts() + 63) / 64) * 4.0;
}

bool PairReachability::set(int p, int q) {
  uint64_t& w = row(p)[q >> 6];
  const uint64_t bit = uint64_t(1) << (q & 63);
  if (w & bit) return false;
  w |= bit;
  row(q)[p >> 6] |= uint64_t(1) << (p & 63);
  return true;
}

PairReachability::PairReachability(const GroundTask& task, SearchLimits* limits)
    : num_facts_(task.numFacts()), words_(std::max(1, (task.numFacts() + 63) / 64)) {
  bits_.assign(size_t(num_facts_) * size_t(words_), 0);
  for (int p : task.initialFacts())
    for (int q : task.initialFacts()) set(p, q);
  std::vector<uint64_t> with(words_), del(words_);
  const int no = task.numOperators();
  // Sweeps until nothing changes. An operator is usable when its preconditions are pairwise
  // reachable; then each add holds with the other adds, and with every fact that can hold with
  // all the preconditions and that the operator does not delete.
  bool changed = true;
  while (changed) {
    changed = false;
    if (limits) limits->checkNow();
    for (int o = 0; o < no; ++o) {
      IdRange pre = task.preconditions(o);
      bool usable = true;
      for (int i = 0; i < pre.size() && usable; ++i)
        for (int j = i; j < pre.size() && usable; ++j) usable = together(pre[i], pre[j]);
      if (!usable) continue;
      // with = facts reachable together with every precondition (all reachable facts if none).
      if (pre.empty()) {
        std::fill(with.begin(), with.end(), 0);
        for (int f = 0; f < num_facts_; ++f)
          if (together(f, f)) with[f >> 6] |= uint64_t(1) << (f & 63);
      } else {
        const uint64_t* r0 = row(pre[0]);
        std::copy(r0, r0 + words_, with.begin());
        for (int i = 1; i < pre.size(); ++i) {
          const uint64_t* r = row(pre[i]);
          for (int w = 0; w < words_; ++w) with[w] &= r[w];
        }
      }
      for (int f : task.deletes(o)) with[f >> 6] &= ~(uint64_t(1) << (f & 63));
      for (int f : task.adds(o)) with[f >> 6] |= uint64_t(1) << (f & 63);
      for (int p : task.adds(o)) {
        uint64_t* rp = row(p);
        for (int w = 0; w < words_; ++w) {
          uint64_t fresh = with[w] & ~rp[w];
          while (fresh) {
            const int q = w * 64 + __builtin_ctzll(fresh);
            fresh &= fresh - 1;
            set(p, q);
            changed = true;
          }
        }
      }
    }
  }
}

}  // namespace planner
}  // namespace iropro

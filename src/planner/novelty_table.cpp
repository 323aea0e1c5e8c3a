#include "iropro/planner/novelty_table.h"

namespace iropro {
namespace planner {

NoveltyTable::NoveltyTable(int num_facts) : num_facts_(num_facts) {}

int NoveltyTable::evaluate(uint64_t partition, const std::vector<int>& facts, const std::vector<int>* new_facts,
                           bool record) {
  auto [it, fresh] = tables_.try_emplace(partition);
  Tables& t = it->second;
  if (fresh) {
    t.facts.assign((size_t(num_facts_) + 63) / 64, 0);
    bytes_ += t.facts.size() * sizeof(uint64_t);
    const size_t pair_words = (pairIndex(num_facts_ - 1, num_facts_) + 64) / 64;
    if (max_width_ >= 2 && num_facts_ > 1 && bytes_ + pair_words * sizeof(uint64_t) <= pair_budget_) {
      t.pairs.assign(pair_words, 0);
      bytes_ += pair_words * sizeof(uint64_t);
    }
  }
  // Looking only (record false) stops at the first new tuple of the lowest width.
  auto seen = [record](std::vector<uint64_t>& bits, size_t i) { return record ? !mark(bits, i) : test(bits, i); };
  const std::vector<int>& changed = new_facts ? *new_facts : facts;
  work_ += changed.size() + 1;
  int width = kMaxWidth;
  for (int f : changed)
    if (!seen(t.facts, size_t(f))) {
      width = 1;
      if (!record) return 1;
    }
  if (t.pairs.empty()) return width;
  if (!new_facts) {
    work_ += facts.size() * facts.size() / 2;
    for (size_t b = 1; b < facts.size(); ++b)
      for (size_t a = 0; a < b; ++a)
        if (!seen(t.pairs, pairIndex(facts[a], facts[b])) && width > 2) {
          width = 2;
          if (!record) return 2;
        }
    return width;
  }
  // Only pairs with a new fact: every other pair was recorded with the parent.
  work_ += new_facts->size() * facts.size();
  for (int n : *new_facts)
    for (int f : facts) {
      if (f == n) continue;
      if (!seen(t.pairs, f < n ? pairIndex(f, n) : pairIndex(n, f)) && width > 2) {
        width = 2;
        if (!record) return 2;
      }
    }
  return width;
}

}  // namespace planner
}  // namespace iropro

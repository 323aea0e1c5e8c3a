#include "iropro/planner/successor_generator.h"

namespace iropro {
namespace planner {

SuccessorGenerator::SuccessorGenerator(const GroundTask& task)
    : task_(task), words_(std::max(1, stateWords(task.numFacts()))) {
  const int nf = task.numFacts();
  std::vector<int> uses(nf, 0);
  for (int o = 0; o < task.numOperators(); ++o)
    for (int f : task.preconditions(o)) ++uses[f];
  std::vector<int> watched(task.numOperators(), -1);
  std::vector<int> count(nf, 0);
  for (int o = 0; o < task.numOperators(); ++o) {
    int best = -1;
    for (int f : task.preconditions(o))
      if (best < 0 || uses[f] < uses[best]) best = f;
    watched[o] = best;
    if (best < 0) no_pre_.push_back(o);
    else ++count[best];
  }
  watch_.start.assign(size_t(nf) + 1, 0);
  for (int f = 0; f < nf; ++f) watch_.start[f + 1] = watch_.start[f] + count[f];
  watch_.data.assign(size_t(watch_.start[nf]), 0);
  std::vector<int> fill(watch_.start.begin(), watch_.start.end() - 1);
  for (int o = 0; o < task.numOperators(); ++o)
    if (watched[o] >= 0) watch_.data[size_t(fill[watched[o]]++)] = o;
}

void SuccessorGenerator::applicableOperators(const StateWord* state, std::vector<int>& out) const {
  out.assign(no_pre_.begin(), no_pre_.end());
  for (int w = 0; w < words_; ++w) {
    StateWord bits = state[w];
    while (bits) {
      const int f = w * 64 + __builtin_ctzll(bits);
      bits &= bits - 1;
      for (int o : watch_[f])
        if (isApplicable(task_, o, state)) out.push_back(o);
    }
  }
}

}  // namespace planner
}  // namespace iropro

#include "iropro/planner/interleaved_search.h"

#include <algorithm>

namespace iropro {
namespace planner {

InterleavedSearch::InterleavedSearch(const GroundTask& task, Heuristic& primary, SearchLimits& limits)
    : SearchEngine(task, primary, limits) {}

void InterleavedSearch::add(SteppableSearch* search, double share) {
  parts_.push_back(Part{search, share > 0 ? share : 1.0, true, 1});
}

std::string InterleavedSearch::name() const {
  std::string n = "interleaved portfolio of ";
  for (size_t i = 0; i < parts_.size(); ++i) n += (i ? " and " : "") + parts_[i].search->name();
  return n;
}

void InterleavedSearch::collectStatistics() {
  stats_ = SearchStatistics{};
  for (const Part& p : parts_) stats_.add(p.search->statistics());
  if (!parts_.empty()) stats_.initial_h = parts_[0].search->statistics().initial_h;
}

bool InterleavedSearch::turn(Part& p) {
  const uint64_t quota = std::max<uint64_t>(1, uint64_t(double(turn_work_) * p.share));
  uint64_t done = 0;
  for (;;) {
    const uint64_t before = p.search->work();
    if (p.search->step(p.chunk)) {
      if (p.search->status() != SearchStatus::kFailed) return true;
      p.running = false;
      report(p.search->name() + " gave up; the others go on");
      return false;
    }
    const uint64_t spent = p.search->work() - before;
    done += std::max<uint64_t>(spent, 1);  // a search that reports no work still ends its turn
    // About eight calls per turn: fewer would overshoot the quota, more would cost calls.
    if (spent < quota / 16 && p.chunk < (uint64_t(1) << 20)) p.chunk *= 2;
    else if (spent > quota / 4 && p.chunk > 1) p.chunk /= 2;
    if (done >= quota) return false;
  }
}

SearchStatus InterleavedSearch::search() {
  plan_.clear();
  winner_ = nullptr;
  auto settle = [&](const Part& p) {
    winner_ = p.search;
    plan_ = p.search->plan();
    collectStatistics();
    return p.search->status();
  };
  try {
    for (Part& p : parts_) {
      p.search->begin();
      if (p.search->step(0)) {  // settled by the initial state
        if (p.search->status() != SearchStatus::kFailed) return settle(p);
        p.running = false;
      }
    }
    for (bool any = true; any;) {
      any = false;
      for (Part& p : parts_) {
        if (!p.running) continue;
        any = true;
        if (turn(p)) return settle(p);
      }
      collectStatistics();
    }
  } catch (...) {
    collectStatistics();
    throw;
  }
  return SearchStatus::kFailed;
}

}  // namespace planner
}  // namespace iropro

#pragma once
// Tabletop problems of the kind the teaching core generates (the domain of the thesis's appendix
// F: on / clear / flat / thin / stackable, objects moved by claw or suction between table
// positions and each other), made from a seed so that every run sees the same tasks.
//
// The initial and goal arrangements are random valid stackings: each object stands on a table
// position or on a clear object it may stand on (the workcell's rules: a base on a position, a
// cube on a position or a base, a roof on a position, a cube or a base; with cubes_on_cubes also
// a cube on a cube, as the tower tasks need). The goal is a random non-empty subset of the goal
// arrangement's "on" facts, so the goal is reachable whenever the arrangement is.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace iropro {
namespace planner {
namespace testing {

struct TabletopSpec {
  int objects = 4;
  int positions = 4;  ///< posA, posB, posC, posM in the thesis; more get posD, posE, ...
  bool cubes_on_cubes = false;
  uint32_t seed = 1;
};

class TabletopTask {
 public:
  explicit TabletopTask(const TabletopSpec& spec) : spec_(spec), rng_(spec.seed) {
    static const char* kPositions[] = {"posA", "posB", "posC", "posM", "posD", "posE", "posF", "posG"};
    for (int p = 0; p < spec.positions && p < 8; ++p) positions_.push_back(kPositions[p]);
    static const char* kTypes[] = {"cube", "base", "roof"};
    for (int i = 0; i < spec.objects; ++i) names_.push_back("obj" + std::to_string(i + 1));
    // Types and arrangements again until both arrangements exist (four bases do not fit on three
    // positions; roofs may take every position first). Towers of cubes always fit.
    for (bool done = false; !done;) {
      types_.clear();
      for (int i = 0; i < spec.objects; ++i) types_.push_back(spec.cubes_on_cubes ? "cube" : kTypes[pick(3)]);
      for (int tries = 0; tries < 20 && !done; ++tries) done = arrange(init_on_) && arrange(goal_on_);
    }
    std::vector<int> idx;
    for (int i = 0; i < spec.objects; ++i) idx.push_back(i);
    for (int i = spec.objects - 1; i > 0; --i) std::swap(idx[size_t(i)], idx[size_t(pick(i + 1))]);
    const int keep = 1 + pick(spec.objects);
    for (int k = 0; k < keep; ++k) goal_objects_.push_back(idx[size_t(k)]);
  }

  std::string problem() const {
    std::string p = "(define (problem tabletop-" + std::to_string(spec_.seed) + ") (:domain iRoPro)\n (:objects";
    for (const std::string& pos : positions_) p += " " + pos;
    p += " - position";
    for (size_t i = 0; i < names_.size(); ++i) p += " " + names_[i] + " - " + types_[i];
    p += ")\n (:init";
    for (size_t i = 0; i < names_.size(); ++i) p += " (on " + names_[i] + " " + init_on_[i] + ")";
    for (const std::string& e : allElements())
      if (clearIn(init_on_, e)) p += " (clear " + e + ")";
    for (const std::string& pos : positions_) p += " (flat " + pos + ")";
    for (size_t i = 0; i < names_.size(); ++i) {
      if (types_[i] != "roof") p += " (flat " + names_[i] + ")";
      if (types_[i] != "base") p += " (thin " + names_[i] + ")";
      for (const std::string& e : allElements())
        if (e != names_[i] && mayStand(int(i), e)) p += " (stackable " + names_[i] + " " + e + ")";
    }
    p += ")\n (:goal (and";
    for (int i : goal_objects_) p += " (on " + names_[size_t(i)] + " " + goal_on_[size_t(i)] + ")";
    return p + ")))\n";
  }

 private:
  int pick(int n) { return int(rng_() % uint32_t(n)); }  // mt19937's output is fixed by the standard

  std::vector<std::string> allElements() const {
    std::vector<std::string> all = positions_;
    all.insert(all.end(), names_.begin(), names_.end());
    return all;
  }
  int objectIndex(const std::string& e) const {
    for (size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == e) return int(i);
    return -1;
  }
  bool mayStand(int obj, const std::string& support) const {
    const int s = objectIndex(support);
    if (s < 0) return true;  // every object may stand on a table position
    const std::string& t = types_[size_t(obj)];
    const std::string& st = types_[size_t(s)];
    if (t == "base") return false;
    if (t == "cube") return st == "base" || (spec_.cubes_on_cubes && st == "cube");
    return st == "cube" || st == "base";  // roof
  }
  static bool clearIn(const std::vector<std::string>& on, const std::string& e) {
    for (const std::string& s : on)
      if (s == e) return false;
    return true;
  }
  bool arrange(std::vector<std::string>& on) {
    const int n = int(names_.size());
    on.assign(size_t(n), "");
    std::vector<int> order;
    for (int i = 0; i < n; ++i) order.push_back(i);
    for (int i = n - 1; i > 0; --i) std::swap(order[size_t(i)], order[size_t(pick(i + 1))]);
    std::vector<std::string> placed_objects;
    for (int o : order) {
      std::vector<std::string> candidates;
      for (const std::string& pos : positions_)
        if (clearIn(on, pos)) candidates.push_back(pos);
      for (const std::string& other : placed_objects)
        if (clearIn(on, other) && mayStand(o, other)) candidates.push_back(other);
      if (candidates.empty()) return false;
      on[size_t(o)] = candidates[size_t(pick(int(candidates.size())))];
      placed_objects.push_back(names_[size_t(o)]);
    }
    return true;
  }

  TabletopSpec spec_;
  std::mt19937 rng_;
  std::vector<std::string> positions_, names_, types_;
  std::vector<std::string> init_on_, goal_on_;
  std::vector<int> goal_objects_;
};

}  // namespace testing
}  // namespace planner
}  // namespace iropro

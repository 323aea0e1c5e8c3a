#pragma once
// Time and memory budgets shared by grounding and search. Checking is cheap enough for inner loops
// (the clock is read every 64 calls, the resident set size every 4096); running out throws
// LimitExceeded, which the Planner turns into the TIME_LIMIT or MEMORY_LIMIT outcome.
//
// Time is the CPU time of the thread that plans, as FF and Fast Downward count it, not the wall
// clock: the same problem gets the same search whatever else the machine is doing (on a loaded
// CI machine a wall-clock budget of 60 s once ran out on a search that needs 3 s alone).
#include <cstddef>
#include <exception>

namespace iropro {
namespace planner {

class LimitExceeded : public std::exception {
 public:
  enum Kind { kTime, kMemory };
  explicit LimitExceeded(Kind kind) : kind_(kind) {}
  Kind kind() const { return kind_; }
  const char* what() const noexcept override { return kind_ == kTime ? "time limit reached" : "memory limit reached"; }

 private:
  Kind kind_;
};

class SearchLimits {
 public:
  /// time_limit_s <= 0 and memory_limit_mb == 0 mean "no limit".
  explicit SearchLimits(double time_limit_s = 0, std::size_t memory_limit_mb = 0);

  /// Throws LimitExceeded when a budget is used up.
  void check() {
    if ((++calls_ & 63u) != 0) return;
    checkTime();
    if ((calls_ & 4095u) == 0) checkMemory();
  }
  /// Checks both budgets now.
  void checkNow() {
    checkTime();
    checkMemory();
  }
  void checkTime();
  void checkMemory();
  /// CPU seconds this thread has used since the limits were made.
  double elapsedSeconds() const;
  /// CPU seconds the calling thread has used so far.
  static double threadCpuSeconds();
  double timeLimitSeconds() const { return time_limit_s_; }
  std::size_t memoryLimitMb() const { return memory_limit_mb_; }

  /// Current resident set size of this process in MB (0 when unknown).
  static double residentMb();
  /// Peak resident set size of this process in MB.
  static double peakResidentMb();

 private:
  double start_;
  double time_limit_s_;
  std::size_t memory_limit_mb_;
  unsigned calls_ = 0;
};

}  // namespace planner
}  // namespace iropro

#include "iropro/planner/search_limits.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <ctime>

namespace iropro {
namespace planner {

SearchLimits::SearchLimits(double time_limit_s, std::size_t memory_limit_mb)
    : start_(threadCpuSeconds()), time_limit_s_(time_limit_s), memory_limit_mb_(memory_limit_mb) {}

double SearchLimits::threadCpuSeconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0;
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

double SearchLimits::elapsedSeconds() const { return threadCpuSeconds() - start_; }

void SearchLimits::checkTime() {
  if (time_limit_s_ > 0 && elapsedSeconds() > time_limit_s_) throw LimitExceeded(LimitExceeded::kTime);
}

void SearchLimits::checkMemory() {
  if (memory_limit_mb_ > 0 && residentMb() > double(memory_limit_mb_)) throw LimitExceeded(LimitExceeded::kMemory);
}

double SearchLimits::residentMb() {
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  long size = 0, resident = 0;
  int n = std::fscanf(f, "%ld %ld", &size, &resident);
  std::fclose(f);
  if (n != 2) return 0;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double SearchLimits::peakResidentMb() {
  // VmHWM is the peak of this program's own address space. (getrusage's ru_maxrss would also count
  // pages of the process that forked us, which Linux carries over exec.)
  FILE* f = std::fopen("/proc/self/status", "r");
  if (f) {
    char line[256];
    long kb = -1;
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmHWM: %ld kB", &kb) == 1) break;
    std::fclose(f);
    if (kb >= 0) return double(kb) / 1024.0;
  }
  struct rusage ru;
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return double(ru.ru_maxrss) / 1024.0;
}

}  // namespace planner
}  // namespace iropro

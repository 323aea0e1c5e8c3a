// iropro_ff -o DOMAIN -f PROBLEM [-t SECONDS] [-m MB] [--plan-file FILE] [-q]
//           [--optimal [--optimal-time SECONDS]]
//
// FF-style command line: progress on stdout, the plan in IPC format in FILE. Exit codes: 0 plan
// found (including the empty plan), 1 input error, 2 proved unsolvable, 3 time or memory limit.
#include <sys/resource.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <new>
#include <sstream>
#include <string>

#include "iropro/planner/planner.h"

using namespace iropro::planner;

namespace {

const char* kUsage =
    "usage: iropro_ff -o DOMAIN -f PROBLEM [-t SECONDS] [-m MB] [--plan-file FILE] [-q]\n"
    "                 [--optimal [--optimal-time SECONDS]]\n"
    "  -o DOMAIN          PDDL domain file\n"
    "  -f PROBLEM         PDDL problem file\n"
    "  -t SECONDS         time limit (default: none)\n"
    "  -m MB              memory limit in MB (default: 4096)\n"
    "  --plan-file FILE   write the plan there, one (action args...) per line\n"
    "  -q                 quiet: no progress, only the outcome line\n"
    "  --optimal          a shortest plan: A* with LM-cut; if it runs out of its budget, the\n"
    "                     satisficing search answers and a warning says so\n"
    "  --optimal-time S   seconds for the optimal search (default and at most: half of -t;\n"
    "                     without -t, none: A* runs until it is done)\n"
    "  --optimal-heuristic lmcut|hmax   admissible heuristic of the optimal search (default lmcut)\n"
    "  --improve S        spend up to S seconds shortening the plan found (weighted A*, then A*\n"
    "                     with LM-cut; stops when the plan is proved shortest)\n"
    "  --search NAME      the satisficing search: gbfs (greedy best-first on h_FF), lama (lazy\n"
    "                     greedy search on h_FF + landmark count), bfws (best-first width\n"
    "                     search: novelty, then open goals), lama+bfws (lama and bfws in turns);\n"
    "                     ehc-NAME: enforced hill-climbing first, NAME if it gives up; ff is\n"
    "                     ehc-gbfs, FF's own strategy\n"
    "search variants (for experiments):\n"
    "  --no-ehc           skip enforced hill-climbing, run the complete search only\n"
    "  --complete NAME    the complete search alone: gbfs, lama, bfws or lama+bfws\n"
    "  --width-share X    lama+bfws: bfws gets X of the work for every 1 of lama (default 0.5)\n"
    "  --width-prune K    bfws drops states of novelty above K (1 or 2; 0 keeps all; default:\n"
    "                     2 in lama+bfws, 0 alone)\n"
    "  --width-landmarks, --width-goals  bfws measures progress by the landmark count or by\n"
    "                     the open goals (default: landmarks in lama+bfws, goals alone)\n"
    "  --width-dead-ends  bfws checks every state it keeps for a dead end, not only anchors\n"
    "  --ehc-all          enforced hill-climbing over all operators, not only helpful ones\n"
    "  --no-agd           no added-goal-deletion pruning in enforced hill-climbing\n"
    "  --no-agenda        no goal agenda: enforced hill-climbing on the whole goal at once\n"
    "  --plateau N        hand over to the complete search after a plateau of N evaluations\n"
    "                     (default 20000; 0 = never, as FF)\n"
    "exit codes: 0 plan found (also the empty plan), 1 input error, 2 proved unsolvable,\n"
    "            3 time or memory limit\n";

bool readFile(const std::string& path, std::string& out, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = "cannot read " + path + ": " + std::strerror(errno);
    return false;
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  return true;
}

int usageError(const std::string& what) {
  std::fprintf(stderr, "iropro_ff: %s\n%s", what.c_str(), kUsage);
  return 1;
}

bool parseNumber(const char* text, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text, &end);
  return errno == 0 && end != text && *end == '\0' && out >= 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string domain_path, problem_path, plan_path;
  double time_limit = 0, memory_mb = 4096;
  bool quiet = false;
  PlannerOptions variants;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)what;
      return argv[++i];
    };
    if (a == "--optimal") {
      variants.optimal = true;
    } else if (a == "--optimal-time") {
      double s = 0;
      if (i + 1 >= argc || !parseNumber(argv[++i], s)) return usageError("--optimal-time needs a number of seconds");
      variants.optimal_time_limit_s = s;
    } else if (a == "--optimal-heuristic") {
      const std::string v = i + 1 < argc ? argv[++i] : "";
      if (v == "lmcut") variants.optimal_heuristic = PlannerOptions::OptimalHeuristic::kLmCut;
      else if (v == "hmax") variants.optimal_heuristic = PlannerOptions::OptimalHeuristic::kHMax;
      else return usageError("--optimal-heuristic needs lmcut or hmax, got '" + v + "'");
    } else if (a == "--plateau") {
      double n = 0;
      if (i + 1 >= argc || !parseNumber(argv[++i], n)) return usageError("--plateau needs a number of evaluations");
      variants.plateau_limit = uint64_t(n);
    } else if (a == "-o" || a == "-f" || a == "-t" || a == "-m" || a == "--plan-file") {
      const char* v = value(a.c_str());
      if (!v) return usageError(a + " needs a value");
      if (a == "-o") domain_path = v;
      else if (a == "-f") problem_path = v;
      else if (a == "--plan-file") plan_path = v;
      else if (a == "-t" && !parseNumber(v, time_limit))
        return usageError("-t needs a number of seconds, got " + std::string(v));
      else if (a == "-m" && (!parseNumber(v, memory_mb) || memory_mb < 1))
        return usageError("-m needs a number of MB (at least 1), got " + std::string(v));
    } else if (a == "-q") {
      quiet = true;
    } else if (a == "--improve") {
      double s = 0;
      if (i + 1 >= argc || !parseNumber(argv[++i], s)) return usageError("--improve needs a number of seconds");
      variants.improve_time_s = s;
    } else if (a == "--search") {
      const std::string v = i + 1 < argc ? argv[++i] : "";
      if (!setSearchByName(v, variants))
        return usageError("--search needs " + std::string(kSearchNames) + ", got '" + v + "'");
    } else if (a == "--complete") {
      const std::string v = i + 1 < argc ? argv[++i] : "";
      const bool ehc = variants.enforced_hill_climbing;
      if (v == "ff" || v.rfind("ehc-", 0) == 0 || !setSearchByName(v, variants))
        return usageError("--complete needs gbfs, lama, bfws or lama+bfws, got '" + v + "'");
      variants.enforced_hill_climbing = ehc;
    } else if (a == "--width-prune") {
      double k = 0;
      if (i + 1 >= argc || !parseNumber(argv[++i], k) || (k != 0 && k != 1 && k != 2))
        return usageError("--width-prune needs 0, 1 or 2");
      variants.width_prune_above = int(k);
    } else if (a == "--width-dead-ends") {
      variants.width_dead_ends = true;
    } else if (a == "--width-landmarks" || a == "--width-goals") {
      variants.width_landmarks = a == "--width-landmarks" ? 1 : 0;
    } else if (a == "--width-share") {
      double w = 0;
      if (i + 1 >= argc || !parseNumber(argv[++i], w) || w <= 0)
        return usageError("--width-share needs a positive number (the landmark search has 1)");
      variants.width_share = w;
    } else if (a == "--no-ehc") {
      variants.enforced_hill_climbing = false;
    } else if (a == "--ehc-all") {
      variants.helpful_pruning = false;
    } else if (a == "--no-agenda") {
      variants.goal_agenda = false;
    } else if (a == "--no-agd") {
      variants.added_goal_deletion = false;
    } else if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else {
      return usageError("unknown argument " + a);
    }
  }
  if (domain_path.empty() || problem_path.empty()) return usageError("both -o DOMAIN and -f PROBLEM are needed");

  // The address-space cap is the backstop (allocation fails -> bad_alloc -> memory limit); the
  // planner's own resident-size check normally stops first, a little below it.
  struct rlimit rl;
  const rlim_t cap = rlim_t((memory_mb + 64) * 1024.0 * 1024.0);
  if (getrlimit(RLIMIT_AS, &rl) == 0 && (rl.rlim_max == RLIM_INFINITY || cap < rl.rlim_max)) {
    rl.rlim_cur = cap;
    setrlimit(RLIMIT_AS, &rl);
  }

  std::string domain_text, problem_text, error;
  if (!readFile(domain_path, domain_text, error) || !readFile(problem_path, problem_text, error)) {
    std::printf("input error: %s\n", error.c_str());
    return 1;
  }

  PlannerOptions options = variants;
  options.time_limit_s = time_limit;
  options.memory_limit_mb = std::size_t(memory_mb);
  Planner planner(options);
  if (!quiet) planner.setProgressCallback([](const std::string& line) { std::printf("%s\n", line.c_str()); });
  PlannerResult r;
  try {
    r = planner.solve(domain_text, domain_path, problem_text, problem_path);
  } catch (const std::bad_alloc&) {
    std::printf("memory limit: out of memory\n");
    return 3;
  }
  if (quiet) {
    std::printf("%s\n", r.message.c_str());
    for (const std::string& w : r.warnings)
      std::printf("%s%s\n", w.find("warning:") == std::string::npos ? "warning: " : "", w.c_str());
    std::printf("peak memory: %.0f kB\n", SearchLimits::peakResidentMb() * 1024.0);
    for (const std::string& u : r.unreachable_goals) std::printf("unreachable goal: %s\n", u.c_str());
  }
  if (r.outcome == PlanOutcome::kPlanFound || r.outcome == PlanOutcome::kEmptyPlan) {
    if (!quiet) {
      for (size_t i = 0; i < r.steps.size(); ++i)
        std::printf("%s %4zu: %s\n", i == 0 ? "step" : "    ", i, r.steps[i].pddl().c_str());
    }
    if (!plan_path.empty()) {
      std::ofstream out(plan_path, std::ios::binary | std::ios::trunc);
      out << formatPlan(r.steps);
      out.close();
      if (!out) {
        std::printf("input error: cannot write the plan to %s: %s\n", plan_path.c_str(), std::strerror(errno));
        return 1;
      }
    }
  }
  if (!quiet)
    std::printf(
        "time: %.2f ms parsing, %.2f ms grounding, %.2f ms searching, %.2f ms in all; "
        "%llu states evaluated, %llu expanded; peak memory %.1f MB\n",
        r.parse_seconds * 1e3, r.ground_seconds * 1e3, r.search_seconds * 1e3, r.seconds * 1e3,
        (unsigned long long)r.search.evaluated, (unsigned long long)r.search.expanded, SearchLimits::peakResidentMb());
  std::fflush(stdout);
  switch (r.outcome) {
    case PlanOutcome::kPlanFound:
    case PlanOutcome::kEmptyPlan: return 0;
    case PlanOutcome::kParseError: return 1;
    case PlanOutcome::kUnsolvable: return 2;
    case PlanOutcome::kTimeLimit:
    case PlanOutcome::kMemoryLimit: return 3;
  }
  return 1;
}

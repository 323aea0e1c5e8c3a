// libFuzzer target for the PDDL reader (built by bench/fuzz_parser.sh, not by CMake: it needs
// clang's -fsanitize=fuzzer). The first byte picks what the rest of the input is:
//   0: a domain;  1: a problem for the thesis domain;  2: domain '\0' problem, and when both parse
//   the whole planner runs on them with a 20 ms budget (grounding and search see odd tasks too).
// Anything but a ParseError or a clean planner outcome is a bug: an escaping exception aborts,
// and the sanitizers catch memory errors and undefined behaviour.
#include <cstddef>
#include <cstdint>
#include <string>

#include "iropro/planner/pddl_parser.h"
#include "iropro/planner/planner.h"

namespace {
const char* kThesisDomain = R"((define (domain iRoPro) (:requirements :typing :strips)
(:types element position - element object - element cube - object base - object roof - object)
(:predicates (clear ?e - element) (thin ?e - element) (flat ?e - element)
 (on ?obj2 - object ?obj1 - element) (stackable ?obj2 - object ?obj1 - element))
(:action move-vacuum :parameters (?obj - object ?fromLoc - element ?toLoc - element)
 :precondition (and (on ?obj ?fromLoc) (clear ?toLoc) (not (clear ?fromLoc)) (flat ?obj) (stackable ?obj ?toLoc) (clear ?obj))
 :effect (and (on ?obj ?toLoc) (not (clear ?toLoc)) (clear ?fromLoc) (not (on ?obj ?fromLoc))))
(:action side-pp :parameters (?obj - object ?fromLoc - element ?toLoc - element)
 :precondition (and (on ?obj ?fromLoc) (clear ?toLoc) (thin ?obj) (stackable ?obj ?fromLoc) (not (clear ?obj)))
 :effect (and (on ?obj ?toLoc) (not (clear ?fromLoc)) (clear ?fromLoc) (not (on ?obj ?fromLoc)))))
)";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int mode = data[0] % 3;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  using namespace iropro::planner;
  PddlParser parser;
  try {
    if (mode == 0) {
      parser.parseDomain(text, "fuzz-domain");
    } else if (mode == 1) {
      parser.parseProblem(parser.parseDomain(kThesisDomain, "thesis"), text, "fuzz-problem");
    } else {
      const size_t cut = text.find('\0');
      if (cut == std::string::npos) return 0;
      PlannerOptions opt;
      opt.time_limit_s = 0.02;
      opt.memory_limit_mb = 0;  // the sanitizer's shadow memory would trip a resident-size cap
      Planner(opt).solve(text.substr(0, cut), "fuzz-domain", text.substr(cut + 1), "fuzz-problem");
    }
  } catch (const ParseError&) {
    // The expected answer to bad input.
  }
  return 0;
}

#pragma once
// Reads PDDL domains and problems with :strips :typing :negative-preconditions :equality.
// Anything malformed is a ParseError naming file, line, column and what was expected. Two habits of
// the thesis's appendix F are accepted with a warning: a goal written as a bare list of facts, and
// negated facts in :init (meaningless under the closed world, so they are dropped).
#include <memory>
#include <string>
#include <string_view>

#include "iropro/planner/lifted_task.h"

namespace iropro {
namespace planner {

class PddlParser {
 public:
  /// `source` names the text in messages (a file name, or "domain" for a service request).
  std::shared_ptr<Domain> parseDomain(std::string_view text, const std::string& source) const;
  LiftedTask parseProblem(std::shared_ptr<const Domain> domain, std::string_view text, const std::string& source) const;
};

/// Parses both texts; throws ParseError.
LiftedTask parseTask(std::string_view domain_text, const std::string& domain_source, std::string_view problem_text,
                     const std::string& problem_source);

/// The requirement flags this reader supports.
const char* supportedRequirements();

}  // namespace planner
}  // namespace iropro

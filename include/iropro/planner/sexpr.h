#pragma once
// The bracket structure of a PDDL text, with a position on every node. The reader is iterative and
// caps the nesting depth, so hostile input (a million '(') gives an error instead of a stack
// overflow; atoms are views into the text, which must outlive the tree.
#include <string>
#include <string_view>
#include <vector>

#include "iropro/planner/parse_error.h"

namespace iropro {
namespace planner {

struct SExpr {
  bool is_list = false;
  std::string_view atom;     ///< the token, when !is_list
  std::vector<SExpr> items;  ///< the children, when is_list
  SourcePos pos;             ///< the token, or the list's '('
  SourcePos end;             ///< a list's ')'

  bool isAtom() const { return !is_list; }
  /// True for an atom equal to `word` ignoring ASCII case.
  bool isWord(std::string_view word) const;
};

/// Splits `text` into top-level forms; ';' starts a comment that runs to the end of the line.
/// Throws ParseError on unbalanced parentheses or nesting deeper than `max_depth`.
std::vector<SExpr> readSExprs(std::string_view text, const std::string& source, int max_depth = 256);

/// ASCII lower case: PDDL names compare case-insensitively.
std::string lowerCase(std::string_view s);
bool equalsIgnoreCase(std::string_view a, std::string_view b);

}  // namespace planner
}  // namespace iropro

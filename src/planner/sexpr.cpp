#include "iropro/planner/sexpr.h"

#include <cctype>

namespace iropro {
namespace planner {

ParseError::ParseError(const std::string& source, SourcePos pos, const std::string& message)
    : std::runtime_error(source + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.column) +
                         ": error: " + message),
      source_(source),
      pos_(pos),
      message_(message) {}

std::string formatWarning(const std::string& source, SourcePos pos, const std::string& message) {
  return source + ":" + std::to_string(pos.line) + ":" + std::to_string(pos.column) + ": warning: " + message;
}

static inline char lowerAscii(char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; }

std::string lowerCase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = lowerAscii(c);
  return out;
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (lowerAscii(a[i]) != lowerAscii(b[i])) return false;
  return true;
}

bool SExpr::isWord(std::string_view word) const { return !is_list && equalsIgnoreCase(atom, word); }

namespace {
// Section keywords that only ever head a list directly inside (define ...). Met deeper, they mean
// that a ')' is missing before them, which is a better place to report than the end of the file.
bool isSectionKeyword(std::string_view w) {
  static const char* const kSections[] = {":requirements", ":types", ":constants", ":predicates", ":action",
                                          ":objects",      ":init",  ":goal",      ":domain"};
  for (const char* k : kSections)
    if (equalsIgnoreCase(w, k)) return true;
  return false;
}
inline bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
}  // namespace

std::vector<SExpr> readSExprs(std::string_view text, const std::string& source, int max_depth) {
  std::vector<SExpr> top;
  // The open lists, innermost last. Children are appended to the innermost open list; a closed
  // list is moved into its parent.
  std::vector<SExpr> open;
  SourcePos misplaced_section{};  // first section keyword found nested too deep
  std::string misplaced_name;
  int line = 1;
  size_t line_start = 0;
  const size_t n = text.size();
  size_t i = 0;
  while (i < n) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      line_start = ++i;
      continue;
    }
    if (isSpace(c)) {
      ++i;
      continue;
    }
    if (c == ';') {
      while (i < n && text[i] != '\n') ++i;
      continue;
    }
    SourcePos pos{line, int(i - line_start) + 1};
    if (c == '(') {
      if (int(open.size()) >= max_depth)
        throw ParseError(source, pos,
                         "lists nested deeper than " + std::to_string(max_depth) + " levels: is a ')' missing?");
      open.emplace_back();
      open.back().is_list = true;
      open.back().pos = pos;
      ++i;
    } else if (c == ')') {
      if (open.empty()) throw ParseError(source, pos, "unbalanced ')': no list is open here");
      SExpr done = std::move(open.back());
      open.pop_back();
      done.end = pos;
      (open.empty() ? top : open.back().items).push_back(std::move(done));
      ++i;
    } else {
      size_t j = i;
      // '?' starts a variable even without a space before it: "(aircraft?a)" is "aircraft ?a"
      // (zenotravel writes it so; PDDL names cannot contain '?').
      while (j < n && !isSpace(text[j]) && text[j] != '(' && text[j] != ')' && text[j] != ';' &&
             !(text[j] == '?' && j > i))
        ++j;
      SExpr a;
      a.atom = text.substr(i, j - i);
      a.pos = pos;
      if (open.empty())
        throw ParseError(source, pos, "expected '(' before '" + std::string(a.atom.substr(0, 40)) + "'");
      if (open.size() >= 3 && open.back().items.empty() && misplaced_name.empty() && isSectionKeyword(a.atom)) {
        misplaced_section = pos;
        misplaced_name = std::string(a.atom);
      }
      open.back().items.push_back(std::move(a));
      i = j;
    }
  }
  if (!open.empty() && !misplaced_name.empty())
    throw ParseError(
        source, misplaced_section,
        "unbalanced '(': section '" + misplaced_name + "' starts inside another list, so a ')' is missing before it");
  if (!open.empty())
    throw ParseError(source, open.back().pos,
                     "unbalanced '(': this list is never closed (" + std::to_string(open.size()) +
                         " ')' missing at the end of the file)");
  return top;
}

}  // namespace planner
}  // namespace iropro

#pragma once
// Errors and warnings of the PDDL reader: they always say where (file, line, column) and what was
// expected, because the people who read them edit PDDL by hand or through the teaching GUI.
#include <stdexcept>
#include <string>

namespace iropro {
namespace planner {

/// A place in a PDDL text; line and column count from 1 (0 = unknown).
struct SourcePos {
  int line = 0;
  int column = 0;
};

/// Thrown for malformed input; what() is "file:line:column: error: message".
class ParseError : public std::runtime_error {
 public:
  ParseError(const std::string& source, SourcePos pos, const std::string& message);

  const std::string& source() const { return source_; }
  SourcePos pos() const { return pos_; }
  /// The message without the location prefix.
  const std::string& message() const { return message_; }

 private:
  std::string source_;
  SourcePos pos_;
  std::string message_;
};

/// "file:line:column: warning: message", the form the warnings list carries.
std::string formatWarning(const std::string& source, SourcePos pos, const std::string& message);

}  // namespace planner
}  // namespace iropro

#pragma once
// The parsed planning task before grounding: types, objects, predicates, action schemas, the
// initial state and the goal, with every name resolved to an index. Names compare
// case-insensitively; each keeps the spelling of the file that declared it, so that answers use
// the user's own words (objects: the problem's spelling; actions, predicates, constants: the
// domain's).
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "iropro/planner/parse_error.h"

namespace iropro {
namespace planner {

/// A type hierarchy in which `object` is the universal root unless the domain declares it as a
/// subtype of something else (the thesis does: `object - element`); then the types declared
/// without a parent are roots and `object` is an ordinary type.
class TypeHierarchy {
 public:
  TypeHierarchy();

  /// Id of `name` (case-insensitive), adding it with no parent if new.
  int intern(const std::string& name, SourcePos pos);
  /// Id of `name` or -1.
  int find(const std::string& name) const;
  int objectType() const { return 0; }
  /// Sets a parent; returns false when `type` already has a different one.
  bool setParent(int type, int parent);
  int parent(int type) const { return parent_[type]; }
  const std::string& name(int type) const { return names_[type]; }
  SourcePos pos(int type) const { return pos_[type]; }
  int size() const { return int(names_.size()); }

  /// Completes the hierarchy: parentless types go under a universal `object`, the subtype
  /// relation is closed. Returns the id of a type on a cycle, or -1.
  int finalize();
  /// a is b or a descendant of b (after finalize()).
  bool isSubtypeOf(int a, int b) const { return subtype_[size_t(a) * names_.size() + b] != 0; }
  /// Two type sets share a possible member type.
  bool overlaps(const std::vector<int>& a, const std::vector<int>& b) const;
  /// "cube" or "(either cube roof)".
  std::string describe(const std::vector<int>& types) const;

 private:
  std::vector<std::string> names_;
  std::vector<SourcePos> pos_;
  std::vector<int> parent_;
  std::unordered_map<std::string, int> index_;
  std::vector<char> subtype_;
};

/// An object of the problem or a constant of the domain.
struct ObjectDecl {
  std::string name;
  std::vector<int> types;  ///< several for `(either a b)`: the object is of each
  SourcePos pos;
  bool is_constant = false;
};

struct PredicateDecl {
  std::string name;
  std::vector<std::string> param_names;
  std::vector<std::vector<int>> param_types;
  SourcePos pos;
  int arity() const { return int(param_types.size()); }
};

/// An argument of a lifted atom: an action parameter or an object (constant).
struct Term {
  bool is_variable = false;
  int index = 0;  ///< parameter index, or object id
};

/// (p t1 ... tn), (= t1 t2), or their negation.
struct LiftedLiteral {
  int predicate = -1;  ///< -1 for equality
  std::vector<Term> args;
  bool negated = false;
  SourcePos pos;
  bool isEquality() const { return predicate < 0; }
};

struct ActionSchema {
  std::string name;
  std::vector<std::string> param_names;
  std::vector<std::vector<int>> param_types;
  std::vector<LiftedLiteral> precondition;
  std::vector<LiftedLiteral> effect;  ///< positive = add, negated = delete
  SourcePos pos;
  int numParams() const { return int(param_types.size()); }
};

struct GroundAtom {
  int predicate = -1;  ///< -1 for equality (goals only)
  std::vector<int> args;
};

struct GroundLiteral {
  GroundAtom atom;
  bool negated = false;
  SourcePos pos;
};

struct Domain {
  std::string name;
  std::string source;
  std::vector<std::string> requirements;
  TypeHierarchy types;
  std::vector<ObjectDecl> constants;
  std::vector<PredicateDecl> predicates;
  std::vector<ActionSchema> actions;
  std::vector<std::string> warnings;

  int findPredicate(const std::string& name) const;
  int findConstant(const std::string& name) const;
  int findAction(const std::string& name) const;

  std::unordered_map<std::string, int> predicate_index, constant_index, action_index;
};

/// A domain together with one of its problems: what the grounder reads.
struct LiftedTask {
  std::shared_ptr<const Domain> domain;
  std::string problem_name;
  std::string problem_source;
  std::vector<ObjectDecl> objects;  ///< the domain's constants first, in their order
  std::vector<GroundAtom> init;     ///< positive facts, duplicates removed
  std::vector<GroundLiteral> goal;
  std::vector<std::string> warnings;  ///< the domain's and the problem's

  int findObject(const std::string& name) const;
  std::unordered_map<std::string, int> object_index;

  /// objectFits(o, types): o is of one of `types` (membership is precomputed per type).
  bool objectIsOf(int object, int type) const {
    return member_[size_t(object) * size_t(domain->types.size()) + size_t(type)] != 0;
  }
  bool objectFits(int object, const std::vector<int>& types) const;
  /// Fills the type-membership table; called by the parser once objects are known.
  void computeMembership();

  /// "(on obj1 posA)" in the declared spelling; negated literals as "(not (...))".
  std::string atomText(const GroundAtom& atom) const;
  std::string literalText(const LiftedLiteral& lit, const ActionSchema& schema) const;

 private:
  std::vector<char> member_;
};

}  // namespace planner
}  // namespace iropro

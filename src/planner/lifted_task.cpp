#include "iropro/planner/lifted_task.h"

#include "iropro/planner/sexpr.h"

namespace iropro {
namespace planner {

TypeHierarchy::TypeHierarchy() { intern("object", SourcePos{}); }

int TypeHierarchy::intern(const std::string& name, SourcePos pos) {
  std::string key = lowerCase(name);
  auto it = index_.find(key);
  if (it != index_.end()) return it->second;
  int id = int(names_.size());
  names_.push_back(name);
  pos_.push_back(pos);
  parent_.push_back(-1);
  index_.emplace(std::move(key), id);
  return id;
}

int TypeHierarchy::find(const std::string& name) const {
  auto it = index_.find(lowerCase(name));
  return it == index_.end() ? -1 : it->second;
}

bool TypeHierarchy::setParent(int type, int parent) {
  if (parent_[type] >= 0 && parent_[type] != parent) return false;
  parent_[type] = parent;
  return true;
}

int TypeHierarchy::finalize() {
  const int n = size();
  if (parent_[objectType()] < 0) {
    for (int t = 1; t < n; ++t)
      if (parent_[t] < 0) parent_[t] = objectType();
  }
  subtype_.assign(size_t(n) * size_t(n), 0);
  for (int t = 0; t < n; ++t) {
    int steps = 0;
    for (int a = t; a >= 0; a = parent_[a]) {
      if (++steps > n) return t;  // walked more links than there are types: a cycle
      subtype_[size_t(t) * size_t(n) + size_t(a)] = 1;
    }
  }
  return -1;
}

bool TypeHierarchy::overlaps(const std::vector<int>& a, const std::vector<int>& b) const {
  for (int x : a)
    for (int y : b)
      if (isSubtypeOf(x, y) || isSubtypeOf(y, x)) return true;
  return false;
}

std::string TypeHierarchy::describe(const std::vector<int>& types) const {
  if (types.size() == 1) return names_[types[0]];
  std::string s = "(either";
  for (int t : types) s += " " + names_[t];
  return s + ")";
}

static int findIn(const std::unordered_map<std::string, int>& index, const std::string& name) {
  auto it = index.find(lowerCase(name));
  return it == index.end() ? -1 : it->second;
}

int Domain::findPredicate(const std::string& name) const { return findIn(predicate_index, name); }
int Domain::findConstant(const std::string& name) const { return findIn(constant_index, name); }
int Domain::findAction(const std::string& name) const { return findIn(action_index, name); }
int LiftedTask::findObject(const std::string& name) const { return findIn(object_index, name); }

bool LiftedTask::objectFits(int object, const std::vector<int>& types) const {
  for (int t : types)
    if (objectIsOf(object, t)) return true;
  return false;
}

void LiftedTask::computeMembership() {
  const TypeHierarchy& th = domain->types;
  const size_t nt = size_t(th.size());
  member_.assign(objects.size() * nt, 0);
  for (size_t o = 0; o < objects.size(); ++o)
    for (int declared : objects[o].types)
      for (size_t t = 0; t < nt; ++t)
        if (th.isSubtypeOf(declared, int(t))) member_[o * nt + t] = 1;
}

std::string LiftedTask::atomText(const GroundAtom& atom) const {
  std::string s = "(";
  s += atom.predicate < 0 ? std::string("=") : domain->predicates[atom.predicate].name;
  for (int a : atom.args) s += " " + objects[a].name;
  return s + ")";
}

std::string LiftedTask::literalText(const LiftedLiteral& lit, const ActionSchema& schema) const {
  std::string s = "(";
  s += lit.isEquality() ? std::string("=") : domain->predicates[lit.predicate].name;
  for (const Term& t : lit.args) s += " " + (t.is_variable ? schema.param_names[t.index] : objects[t.index].name);
  s += ")";
  return lit.negated ? "(not " + s + ")" : s;
}

}  // namespace planner
}  // namespace iropro

#include "iropro/planner/grounder.h"

#include <algorithm>
#include <chrono>
#include <limits>

#include "tuple_interner.h"

namespace iropro {
namespace planner {

namespace {

// How one argument position of a literal is matched during a join.
enum ArgKind : int8_t {
  kConst = 0,   // an object named in the schema: must be equal
  kBound = 1,   // a parameter bound earlier in the join: must be equal
  kBind = 2,    // a parameter first seen here: takes the atom's value (if its type fits)
  kRepeat = 3,  // a parameter bound earlier in this same literal: must be equal
};

/// A condition checked once all its parameters are bound: (= a b), (not (= a b)), or the
/// negation of a static atom.
struct Constraint {
  enum Kind { kEqual, kNotEqual, kNotStatic } kind;
  int literal = -1;  // index into the schema's precondition (kNotStatic)
  Term a, b;         // the two terms (kEqual, kNotEqual)
  std::vector<int> vars;
};

struct JoinStep {
  int literal = -1;  // index into the schema's precondition
  bool fully_bound = false;
  std::vector<int8_t> kind;
  std::vector<int> value;            // object (kConst) or parameter index
  std::vector<int> known_positions;  // kConst / kBound positions, for picking an index list
  std::vector<int> checks;           // constraints that become decidable after this step
};

struct JoinOrder {
  JoinStep trigger;                  // the literal matched against the new atom (if any)
  std::vector<int> checks_at_start;  // decidable right after the trigger
  std::vector<JoinStep> steps;
  std::vector<int> free_params;  // in no positive literal: enumerated over their type
  std::vector<std::vector<int>> checks_after_free;
};

struct PreparedSchema {
  int index = 0;
  const ActionSchema* schema = nullptr;
  std::vector<int> positive;         // positive non-equality precondition literals
  std::vector<int> negative_fluent;  // negated fluent literals (handled after the fixpoint)
  std::vector<Constraint> constraints;
  std::vector<std::vector<char>> allowed;    // per parameter: allowed[object]
  std::vector<std::vector<int>> candidates;  // per parameter: the objects that fit
  bool has_fluent_positive = false;
  JoinOrder initial;
  std::vector<JoinOrder> triggered;  // per entry of `positive` (fluent ones only are used)
  int phase1_instances = 0;
  int phase2_instances = 0;
};

/// fact -> operators lists from operator -> facts lists, for the operators `keep` accepts; with
/// `unless`, an operator is left out of the list of a fact that is also in its `unless` list.
template <typename Keep>
IdLists invertLists(int num_facts, const IdLists& lists, Keep keep, const IdLists* unless = nullptr) {
  IdLists out;
  out.start.assign(size_t(num_facts) + 1, 0);
  auto included = [&](int o, int f) {
    return !unless || !std::binary_search((*unless)[o].begin(), (*unless)[o].end(), f);
  };
  const int n = lists.size();
  for (int o = 0; o < n; ++o)
    if (keep(o))
      for (int f : lists[o])
        if (included(o, f)) ++out.start[size_t(f) + 1];
  for (int f = 0; f < num_facts; ++f) out.start[size_t(f) + 1] += out.start[size_t(f)];
  out.data.assign(size_t(out.start[size_t(num_facts)]), 0);
  std::vector<int> fill(out.start.begin(), out.start.end() - 1);
  for (int o = 0; o < n; ++o)
    if (keep(o))
      for (int f : lists[o])
        if (included(o, f)) out.data[size_t(fill[f]++)] = o;
  return out;
}

}  // namespace

/// The working state of one grounding run.
class GrounderImpl {
 public:
  GrounderImpl(const LiftedTask& t, SearchLimits* limits, bool prune)
      : t_(t), d_(*t.domain), limits_(limits), prune_(prune) {}

  GroundingResult run(std::shared_ptr<const LiftedTask> owner);

 private:
  void prepare();
  JoinOrder makeOrder(PreparedSchema& ps, int trigger_pos);
  void indexAtom(int id);
  void fixpoint();
  void join(PreparedSchema& ps, const JoinOrder& ord, size_t depth);
  void enumerateFree(PreparedSchema& ps, const JoinOrder& ord, size_t i);
  bool checksPass(const PreparedSchema& ps, const std::vector<int>& checks);
  void emit(PreparedSchema& ps);
  int groundLiteral(const LiftedLiteral& lit, const int* binding, bool insert);
  bool matchTrigger(PreparedSchema& ps, const JoinStep& st, int atom);
  std::string whyImpossible(const PreparedSchema& ps, const std::vector<char>& atom_reached);
  bool literalCanMatch(const PreparedSchema& ps, const LiftedLiteral& lit, const std::vector<char>& atom_reached);

  const LiftedTask& t_;
  const Domain& d_;
  SearchLimits* limits_;
  bool prune_;
  int num_objects_ = 0;
  std::vector<char> fluent_;  // per predicate
  std::vector<PreparedSchema> schemas_;
  std::vector<std::vector<std::pair<int, int>>> triggers_;  // per predicate: (schema, positive idx)

  TupleInterner atoms_;         // [predicate, args...]
  std::vector<char> in_index_;  // per atom
  std::vector<char> in_init_;   // per atom
  std::vector<int> queue_;
  std::vector<std::vector<int>> all_of_pred_;
  std::vector<size_t> arg_index_offset_;  // per predicate
  std::vector<std::vector<int>> arg_index_;
  TupleInterner actions_;  // [schema, args...]
  std::vector<int> binding_;
  std::vector<int> key_;
  GroundingStatistics stats_;
};

void GrounderImpl::prepare() {
  num_objects_ = int(t_.objects.size());
  fluent_.assign(d_.predicates.size(), 0);
  for (const ActionSchema& a : d_.actions)
    for (const LiftedLiteral& l : a.effect) fluent_[l.predicate] = 1;
  for (size_t p = 0; p < d_.predicates.size(); ++p) stats_.static_predicates += fluent_[p] ? 0 : 1;

  all_of_pred_.assign(d_.predicates.size(), {});
  arg_index_offset_.resize(d_.predicates.size());
  size_t total = 0;
  for (size_t p = 0; p < d_.predicates.size(); ++p) {
    arg_index_offset_[p] = total;
    total += size_t(d_.predicates[p].arity()) * size_t(num_objects_);
  }
  arg_index_.assign(total, {});
  triggers_.assign(d_.predicates.size(), {});

  schemas_.resize(d_.actions.size());
  for (size_t s = 0; s < d_.actions.size(); ++s) {
    PreparedSchema& ps = schemas_[s];
    ps.index = int(s);
    ps.schema = &d_.actions[s];
    const ActionSchema& a = *ps.schema;
    ps.allowed.assign(a.numParams(), std::vector<char>(num_objects_, 0));
    ps.candidates.assign(a.numParams(), {});
    for (int v = 0; v < a.numParams(); ++v)
      for (int o = 0; o < num_objects_; ++o)
        if (t_.objectFits(o, a.param_types[v])) {
          ps.allowed[v][o] = 1;
          ps.candidates[v].push_back(o);
        }
    for (size_t i = 0; i < a.precondition.size(); ++i) {
      const LiftedLiteral& l = a.precondition[i];
      auto varsOf = [&]() {
        std::vector<int> vars;
        for (const Term& x : l.args)
          if (x.is_variable && std::find(vars.begin(), vars.end(), x.index) == vars.end()) vars.push_back(x.index);
        return vars;
      };
      if (l.isEquality()) {
        Constraint c;
        c.kind = l.negated ? Constraint::kNotEqual : Constraint::kEqual;
        c.a = l.args[0];
        c.b = l.args[1];
        c.vars = varsOf();
        ps.constraints.push_back(c);
      } else if (!l.negated) {
        ps.positive.push_back(int(i));
        if (fluent_[l.predicate]) ps.has_fluent_positive = true;
      } else if (!fluent_[l.predicate]) {
        Constraint c;
        c.kind = Constraint::kNotStatic;
        c.literal = int(i);
        c.vars = varsOf();
        ps.constraints.push_back(c);
      } else {
        ps.negative_fluent.push_back(int(i));
      }
    }
    ps.initial = makeOrder(ps, -1);
    ps.triggered.resize(ps.positive.size());
    for (size_t k = 0; k < ps.positive.size(); ++k) {
      const LiftedLiteral& l = a.precondition[ps.positive[k]];
      if (!fluent_[l.predicate]) continue;
      ps.triggered[k] = makeOrder(ps, int(k));
      triggers_[l.predicate].emplace_back(int(s), int(k));
    }
  }
}

JoinOrder GrounderImpl::makeOrder(PreparedSchema& ps, int trigger_pos) {
  const ActionSchema& a = *ps.schema;
  JoinOrder ord;
  std::vector<char> bound(a.numParams(), 0);
  auto makeStep = [&](int lit_index) {
    const LiftedLiteral& l = a.precondition[lit_index];
    JoinStep st;
    st.literal = lit_index;
    st.fully_bound = true;
    for (size_t k = 0; k < l.args.size(); ++k) {
      const Term& x = l.args[k];
      if (!x.is_variable) {
        st.kind.push_back(kConst);
        st.value.push_back(x.index);
        st.known_positions.push_back(int(k));
      } else if (bound[x.index] == 1) {
        st.kind.push_back(kBound);
        st.value.push_back(x.index);
        st.known_positions.push_back(int(k));
      } else if (bound[x.index] == 2) {
        st.kind.push_back(kRepeat);
        st.value.push_back(x.index);
      } else {
        st.kind.push_back(kBind);
        st.value.push_back(x.index);
        bound[x.index] = 2;  // bound within this literal
        st.fully_bound = false;
      }
    }
    for (char& b : bound)
      if (b == 2) b = 1;
    return st;
  };
  std::vector<char> done_constraint(ps.constraints.size(), 0);
  auto collectChecks = [&](std::vector<int>& out) {
    for (size_t c = 0; c < ps.constraints.size(); ++c) {
      if (done_constraint[c]) continue;
      bool ready = true;
      for (int v : ps.constraints[c].vars) ready = ready && bound[v];
      if (ready) {
        done_constraint[c] = 1;
        out.push_back(int(c));
      }
    }
  };
  std::vector<int> remaining;
  for (size_t k = 0; k < ps.positive.size(); ++k)
    if (int(k) != trigger_pos) remaining.push_back(ps.positive[k]);
  if (trigger_pos >= 0) ord.trigger = makeStep(ps.positive[trigger_pos]);
  collectChecks(ord.checks_at_start);
  while (!remaining.empty()) {
    // Greedy: the literal with the most known argument positions (fully known ones are plain
    // lookups), static ones first on ties since they are usually the more selective.
    size_t best = 0;
    long best_score = std::numeric_limits<long>::min();
    for (size_t i = 0; i < remaining.size(); ++i) {
      const LiftedLiteral& l = a.precondition[remaining[i]];
      int known = 0, unknown = 0;
      for (const Term& x : l.args) (!x.is_variable || bound[x.index]) ? ++known : ++unknown;
      long score = unknown == 0 ? 1000000 : known * 1000 - unknown * 10 + (fluent_[l.predicate] ? 0 : 5);
      if (score > best_score) {
        best_score = score;
        best = i;
      }
    }
    ord.steps.push_back(makeStep(remaining[best]));
    remaining.erase(remaining.begin() + long(best));
    collectChecks(ord.steps.back().checks);
  }
  for (int v = 0; v < a.numParams(); ++v)
    if (!bound[v]) {
      ord.free_params.push_back(v);
      bound[v] = 1;
      ord.checks_after_free.emplace_back();
      collectChecks(ord.checks_after_free.back());
    }
  return ord;
}

void GrounderImpl::indexAtom(int id) {
  in_index_[id] = 1;
  const int* a = atoms_.get(id);
  const int p = a[0];
  all_of_pred_[p].push_back(id);
  const int arity = atoms_.length(id) - 1;
  for (int k = 0; k < arity; ++k)
    arg_index_[arg_index_offset_[p] + size_t(k) * size_t(num_objects_) + size_t(a[1 + k])].push_back(id);
}

int GrounderImpl::groundLiteral(const LiftedLiteral& lit, const int* binding, bool insert) {
  key_.clear();
  key_.push_back(lit.predicate);
  for (const Term& x : lit.args) key_.push_back(x.is_variable ? binding[x.index] : x.index);
  if (!insert) return atoms_.find(key_.data(), int(key_.size()));
  auto r = atoms_.insert(key_.data(), int(key_.size()));
  if (r.second) {
    in_index_.push_back(0);
    in_init_.push_back(0);
    queue_.push_back(r.first);
  }
  return r.first;
}

bool GrounderImpl::checksPass(const PreparedSchema& ps, const std::vector<int>& checks) {
  for (int c : checks) {
    const Constraint& k = ps.constraints[c];
    if (k.kind == Constraint::kNotStatic) {
      int id = groundLiteral(ps.schema->precondition[k.literal], binding_.data(), false);
      if (id >= 0 && in_index_[id]) return false;
    } else {
      int va = k.a.is_variable ? binding_[k.a.index] : k.a.index;
      int vb = k.b.is_variable ? binding_[k.b.index] : k.b.index;
      if ((va == vb) != (k.kind == Constraint::kEqual)) return false;
    }
  }
  return true;
}

void GrounderImpl::emit(PreparedSchema& ps) {
  key_.clear();
  key_.push_back(ps.index);
  key_.insert(key_.end(), binding_.begin(), binding_.begin() + ps.schema->numParams());
  auto r = actions_.insert(key_.data(), int(key_.size()));
  if (!r.second) return;
  ++ps.phase1_instances;
  if (limits_) limits_->check();
  for (const LiftedLiteral& e : ps.schema->effect)
    if (!e.negated) groundLiteral(e, binding_.data(), true);
}

void GrounderImpl::enumerateFree(PreparedSchema& ps, const JoinOrder& ord, size_t i) {
  if (i == ord.free_params.size()) {
    emit(ps);
    return;
  }
  const int v = ord.free_params[i];
  for (int o : ps.candidates[v]) {
    binding_[v] = o;
    if (checksPass(ps, ord.checks_after_free[i])) enumerateFree(ps, ord, i + 1);
  }
}

void GrounderImpl::join(PreparedSchema& ps, const JoinOrder& ord, size_t depth) {
  if (depth == ord.steps.size()) {
    enumerateFree(ps, ord, 0);
    return;
  }
  const JoinStep& st = ord.steps[depth];
  const LiftedLiteral& lit = ps.schema->precondition[st.literal];
  if (st.fully_bound) {
    int id = groundLiteral(lit, binding_.data(), false);
    if (id < 0 || !in_index_[id]) return;
    if (checksPass(ps, st.checks)) join(ps, ord, depth + 1);
    return;
  }
  const int p = lit.predicate;
  const std::vector<int>* cand = &all_of_pred_[p];
  for (int k : st.known_positions) {
    const int v = st.kind[k] == kConst ? st.value[k] : binding_[st.value[k]];
    const std::vector<int>& list = arg_index_[arg_index_offset_[p] + size_t(k) * size_t(num_objects_) + size_t(v)];
    if (list.size() < cand->size()) cand = &list;
  }
  const size_t arity = st.kind.size();
  // The candidate list is not modified while we recurse (new atoms wait in the queue), but the
  // atom storage may grow, so the atom pointer is fetched per candidate.
  for (size_t ci = 0; ci < cand->size(); ++ci) {
    const int* args = atoms_.get((*cand)[ci]) + 1;
    bool ok = true;
    for (size_t k = 0; k < arity && ok; ++k) {
      const int x = args[k];
      switch (st.kind[k]) {
        case kConst: ok = x == st.value[k]; break;
        case kBound:
        case kRepeat: ok = x == binding_[st.value[k]]; break;
        case kBind:
          ok = ps.allowed[st.value[k]][x] != 0;
          binding_[st.value[k]] = x;
          break;
      }
    }
    if (ok && checksPass(ps, st.checks)) join(ps, ord, depth + 1);
  }
}

bool GrounderImpl::matchTrigger(PreparedSchema& ps, const JoinStep& st, int atom) {
  const int* args = atoms_.get(atom) + 1;
  for (size_t k = 0; k < st.kind.size(); ++k) {
    const int x = args[k];
    switch (st.kind[k]) {
      case kConst:
        if (x != st.value[k]) return false;
        break;
      case kBound:
      case kRepeat:
        if (x != binding_[st.value[k]]) return false;
        break;
      case kBind:
        if (!ps.allowed[st.value[k]][x]) return false;
        binding_[st.value[k]] = x;
        break;
    }
  }
  return true;
}

void GrounderImpl::fixpoint() {
  size_t max_params = 0;
  for (const ActionSchema& a : d_.actions) max_params = std::max(max_params, size_t(a.numParams()));
  binding_.assign(max_params + 1, -1);
  // :init: static atoms go straight into the index, fluent ones through the queue.
  for (const GroundAtom& g : t_.init) {
    key_.clear();
    key_.push_back(g.predicate);
    key_.insert(key_.end(), g.args.begin(), g.args.end());
    auto r = atoms_.insert(key_.data(), int(key_.size()));
    if (!r.second) continue;
    in_index_.push_back(0);
    in_init_.push_back(1);
    if (fluent_[g.predicate]) queue_.push_back(r.first);
    else indexAtom(r.first);
  }
  for (PreparedSchema& ps : schemas_)
    if (!ps.has_fluent_positive && checksPass(ps, ps.initial.checks_at_start)) join(ps, ps.initial, 0);
  for (size_t head = 0; head < queue_.size(); ++head) {
    const int id = queue_[head];
    indexAtom(id);
    const int p = atoms_.get(id)[0];
    for (const auto& [s, k] : triggers_[p]) {
      PreparedSchema& ps = schemas_[s];
      const JoinOrder& ord = ps.triggered[k];
      if (matchTrigger(ps, ord.trigger, id) && checksPass(ps, ord.checks_at_start)) join(ps, ord, 0);
    }
  }
}

bool GrounderImpl::literalCanMatch(const PreparedSchema& ps, const LiftedLiteral& lit,
                                   const std::vector<char>& atom_reached) {
  for (int id : all_of_pred_[lit.predicate]) {
    if (!atom_reached[id]) continue;
    const int* args = atoms_.get(id) + 1;
    std::vector<int> seen(ps.schema->numParams(), -1);
    bool ok = true;
    for (size_t k = 0; k < lit.args.size() && ok; ++k) {
      const Term& x = lit.args[k];
      if (!x.is_variable) ok = args[k] == x.index;
      else if (!ps.allowed[x.index][args[k]]) ok = false;
      else if (seen[x.index] >= 0) ok = seen[x.index] == args[k];
      else seen[x.index] = args[k];
    }
    if (ok) return true;
  }
  return false;
}

std::string GrounderImpl::whyImpossible(const PreparedSchema& ps, const std::vector<char>& atom_reached) {
  const ActionSchema& a = *ps.schema;
  const TypeHierarchy& types = d_.types;
  for (int v = 0; v < a.numParams(); ++v)
    if (ps.candidates[v].empty())
      return "no object of type " + types.describe(a.param_types[v]) + " for " + a.param_names[v];
  for (int li : ps.positive) {
    const LiftedLiteral& l = a.precondition[li];
    if (literalCanMatch(ps, l, atom_reached)) continue;
    const std::string text = t_.literalText(l, a);
    if (!fluent_[l.predicate]) return text + " is never true: :init has no such fact and no action adds it";
    bool added = false;
    std::string adders;
    for (const ActionSchema& other : d_.actions)
      for (const LiftedLiteral& e : other.effect)
        if (!e.negated && e.predicate == l.predicate) {
          if (!added || adders.find(other.name) == std::string::npos) adders += (added ? ", " : "") + other.name;
          added = true;
        }
    if (!added) return text + " is never true and no action adds it";
    return text + " never becomes true: the actions that add " + d_.predicates[l.predicate].name + " (" + adders +
           ") never add it for these arguments, or can never be applied";
  }
  for (const Constraint& c : ps.constraints)
    if (c.vars.empty() && c.kind != Constraint::kNotStatic) {
      bool eq = c.a.index == c.b.index;
      if (eq != (c.kind == Constraint::kEqual)) return "its precondition compares two different constants with '='";
    }
  if (ps.phase1_instances > 0 && !ps.negative_fluent.empty()) {
    std::string lits;
    for (int li : ps.negative_fluent) lits += (lits.empty() ? "" : " ") + t_.literalText(a.precondition[li], a);
    return "its negative precondition" + std::string(ps.negative_fluent.size() > 1 ? "s " : " ") + lits +
           " never hold" + (ps.negative_fluent.size() > 1 ? "" : "s") +
           " when the rest does: nothing makes those facts false";
  }
  return "its preconditions can each be true, but never all at once";
}

GroundingResult GrounderImpl::run(std::shared_ptr<const LiftedTask> owner) {
  const auto t0 = std::chrono::steady_clock::now();
  GroundingResult result;
  prepare();
  fixpoint();
  const int num_atoms = atoms_.size();
  const int num_actions = actions_.size();
  stats_.instantiated_actions = num_actions;

  // Fluent atoms become facts; complementary facts are added for negated uses.
  std::vector<int> atom_fact(num_atoms, -1);
  std::vector<int> fact_atom;
  for (int id = 0; id < num_atoms; ++id)
    if (fluent_[atoms_.get(id)[0]]) {
      atom_fact[id] = int(fact_atom.size());
      fact_atom.push_back(id);
    }
  const int num_positive = int(fact_atom.size());
  stats_.reachable_atoms = num_positive;
  std::vector<int> atom_negfact(num_atoms, -1);
  std::vector<int> negfact_atom;
  auto negFact = [&](int atom) {
    if (atom_negfact[atom] < 0) {
      atom_negfact[atom] = num_positive + int(negfact_atom.size());
      negfact_atom.push_back(atom);
    }
    return atom_negfact[atom];
  };

  // The goal; decided parts (static facts, equalities, atoms never reached) are settled here.
  std::vector<int> goal;
  std::vector<std::pair<int, const GroundLiteral*>> goal_facts;  // fact, literal (for messages)
  auto goalText = [&](const GroundLiteral& g) {
    std::string s = t_.atomText(g.atom);
    return g.negated ? "(not " + s + ")" : s;
  };
  for (const GroundLiteral& g : t_.goal) {
    if (g.atom.predicate < 0) {
      if ((g.atom.args[0] == g.atom.args[1]) == g.negated) result.unreachable_goals.push_back(goalText(g));
      continue;
    }
    key_.clear();
    key_.push_back(g.atom.predicate);
    key_.insert(key_.end(), g.atom.args.begin(), g.atom.args.end());
    int id = atoms_.find(key_.data(), int(key_.size()));
    if (!fluent_[g.atom.predicate]) {
      if ((id >= 0) == g.negated) result.unreachable_goals.push_back(goalText(g));
      continue;
    }
    if (g.negated) {
      if (id >= 0) goal_facts.emplace_back(negFact(id), &g);
    } else if (id < 0) {
      result.unreachable_goals.push_back(goalText(g));
    } else {
      goal_facts.emplace_back(atom_fact[id], &g);
    }
  }
  // Complementary facts for the negative preconditions (an atom never reached is always false:
  // no condition, no complementary fact).
  for (int g = 0; g < num_actions; ++g) {
    const int* key = actions_.get(g);
    const PreparedSchema& ps = schemas_[key[0]];
    for (int li : ps.negative_fluent) {
      int id = groundLiteral(ps.schema->precondition[li], key + 1, false);
      if (id >= 0) negFact(id);
    }
  }
  const int num_facts = num_positive + int(negfact_atom.size());

  // Operators over facts, in one pass. A complementary fact follows its atom: added where the
  // atom is deleted, deleted where it is added. Delete-then-add: an atom both deleted and added
  // stays true, so it leaves the delete list.
  IdLists pre, add, del;
  {
    size_t pre_items = 0, eff_items = 0;
    for (const PreparedSchema& ps : schemas_) {
      pre_items += size_t(ps.phase1_instances) * (ps.positive.size() + ps.negative_fluent.size());
      eff_items += size_t(ps.phase1_instances) * ps.schema->effect.size();
    }
    pre.reserve(size_t(num_actions), pre_items);
    add.reserve(size_t(num_actions), eff_items);
    del.reserve(size_t(num_actions), eff_items);
  }
  std::vector<int> lp, la, ld;
  auto sortUnique = [](std::vector<int>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  for (int g = 0; g < num_actions; ++g) {
    const int* key = actions_.get(g);
    const PreparedSchema& ps = schemas_[key[0]];
    const int* b = key + 1;
    lp.clear();
    la.clear();
    ld.clear();
    for (int li : ps.positive) {
      const LiftedLiteral& l = ps.schema->precondition[li];
      if (!fluent_[l.predicate]) continue;
      lp.push_back(atom_fact[groundLiteral(l, b, false)]);
    }
    for (int li : ps.negative_fluent) {
      int id = groundLiteral(ps.schema->precondition[li], b, false);
      if (id >= 0) lp.push_back(atom_negfact[id]);
    }
    for (const LiftedLiteral& e : ps.schema->effect) {
      int id = groundLiteral(e, b, false);
      if (e.negated) {
        if (id >= 0) ld.push_back(atom_fact[id]);
      } else {
        la.push_back(atom_fact[id]);
      }
    }
    sortUnique(lp);
    sortUnique(la);
    sortUnique(ld);
    ld.erase(std::remove_if(ld.begin(), ld.end(), [&](int f) { return std::binary_search(la.begin(), la.end(), f); }),
             ld.end());
    const size_t na = la.size(), nd = ld.size();
    for (size_t i = 0; i < nd; ++i)
      if (atom_negfact[fact_atom[ld[i]]] >= 0) la.push_back(atom_negfact[fact_atom[ld[i]]]);
    for (size_t i = 0; i < na; ++i)
      if (atom_negfact[fact_atom[la[i]]] >= 0) ld.push_back(atom_negfact[fact_atom[la[i]]]);
    pre.add(lp);
    add.add(la);
    del.add(ld);
  }
  std::vector<char> init_true(num_facts, 0);
  for (int f = 0; f < num_positive; ++f) init_true[f] = in_init_[fact_atom[f]];
  for (size_t k = 0; k < negfact_atom.size(); ++k) init_true[num_positive + int(k)] = !in_init_[negfact_atom[k]];

  // Relaxed reachability with the complementary facts: which operators can really fire.
  std::vector<char> fact_reached(num_facts, 0);
  std::vector<char> op_reached(num_actions, 0);
  {
    std::vector<int> counter(num_actions);
    IdLists pre_of = invertIdLists(pre, num_facts);
    std::vector<int> agenda;
    for (int o = 0; o < num_actions; ++o) counter[o] = pre[o].size();
    auto reach = [&](int f) {
      if (!fact_reached[f]) {
        fact_reached[f] = 1;
        agenda.push_back(f);
      }
    };
    auto fire = [&](int o) {
      op_reached[o] = 1;
      for (int f : add[o]) reach(f);
    };
    for (int f = 0; f < num_facts; ++f)
      if (init_true[f]) reach(f);
    for (int o = 0; o < num_actions; ++o)
      if (counter[o] == 0) fire(o);
    for (size_t h = 0; h < agenda.size(); ++h)
      for (int o : pre_of[agenda[h]])
        if (--counter[o] == 0) fire(o);
  }
  for (int o = 0; o < num_actions; ++o)
    if (op_reached[o]) {
      ++stats_.reachable_operators;
      ++schemas_[actions_.get(o)[0]].phase2_instances;
    }
  for (const auto& [f, g] : goal_facts) {
    if (fact_reached[f]) goal.push_back(f);
    else result.unreachable_goals.push_back(goalText(*g));
  }
  std::sort(goal.begin(), goal.end());
  goal.erase(std::unique(goal.begin(), goal.end()), goal.end());

  // Hint material: action schemas without a single applicable instance.
  {
    std::vector<char> atom_reached(num_atoms, 0);
    for (int id = 0; id < num_atoms; ++id)
      atom_reached[id] = atom_fact[id] >= 0 ? fact_reached[atom_fact[id]] : in_init_[id];
    for (PreparedSchema& ps : schemas_)
      if (ps.phase2_instances == 0)
        result.impossible_actions.push_back(ps.schema->name + ": " + whyImpossible(ps, atom_reached));
  }
  if (!result.unreachable_goals.empty()) {
    stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.stats = stats_;
    return result;
  }

  // Backwards relevance: operators that add (effectively) a fact needed by the goal or by another
  // relevant operator. Facts true initially and never deleted are constants and disappear.
  std::vector<char> relevant_fact(num_facts, 0);
  std::vector<char> relevant_op(num_actions, 0);
  {
    // Operators that add f without already requiring it.
    IdLists achievers = invertLists(
        num_facts, add, [&](int o) { return op_reached[o] != 0; }, &pre);
    std::vector<int> agenda;
    auto need = [&](int f) {
      if (!relevant_fact[f]) {
        relevant_fact[f] = 1;
        agenda.push_back(f);
      }
    };
    if (prune_) {
      for (int f : goal) need(f);
      for (size_t h = 0; h < agenda.size(); ++h)
        for (int o : achievers[agenda[h]])
          if (!relevant_op[o]) {
            relevant_op[o] = 1;
            for (int f : pre[o]) need(f);
          }
    } else {
      for (int o = 0; o < num_actions; ++o) relevant_op[o] = op_reached[o];
      for (int f = 0; f < num_facts; ++f) relevant_fact[f] = fact_reached[f];
    }
  }
  std::vector<char> deleted(num_facts, 0);
  for (int o = 0; o < num_actions; ++o)
    if (relevant_op[o])
      for (int f : del[o]) deleted[f] = 1;
  std::vector<int> new_id(num_facts, -1);
  auto task = std::make_shared<GroundTask>();
  task->lifted = std::move(owner);
  for (int f = 0; f < num_facts; ++f) {
    if (!relevant_fact[f] || !fact_reached[f]) continue;
    if (prune_ && init_true[f] && !deleted[f]) continue;  // always true
    new_id[f] = task->numFacts();
    const bool neg = f >= num_positive;
    const int atom = neg ? negfact_atom[f - num_positive] : fact_atom[f];
    const int* a = atoms_.get(atom);
    task->fact_predicate.push_back(a[0]);
    task->fact_negated.push_back(neg ? 1 : 0);
    task->fact_args.add(a + 1, a + atoms_.length(atom));
  }
  auto remap = [&](IdRange r, std::vector<int>& out) {
    out.clear();
    for (int f : r)
      if (new_id[f] >= 0) out.push_back(new_id[f]);
  };
  for (int o = 0; o < num_actions; ++o) {
    if (!relevant_op[o]) continue;
    const int* key = actions_.get(o);
    task->op_schema.push_back(key[0]);
    task->op_args.add(key + 1, key + actions_.length(o));
    remap(pre[o], lp);
    remap(add[o], la);
    remap(del[o], ld);
    task->pre.add(lp);
    task->add.add(la);
    task->del.add(ld);
  }
  for (int f = 0; f < num_facts; ++f)
    if (init_true[f] && new_id[f] >= 0) task->init.push_back(new_id[f]);
  for (int f : goal)
    if (new_id[f] >= 0) task->goal.push_back(new_id[f]);
  stats_.facts = task->numFacts();
  stats_.operators = task->numOperators();
  stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.stats = stats_;
  result.task = std::move(task);
  return result;
}

Grounder::Grounder(std::shared_ptr<const LiftedTask> task) : task_(std::move(task)) {}
Grounder::~Grounder() = default;

GroundingResult Grounder::ground() {
  GrounderImpl impl(*task_, limits_, prune_irrelevant_);
  return impl.run(task_);
}

}  // namespace planner
}  // namespace iropro

#include "iropro/planner/pddl_parser.h"

#include <algorithm>
#include <map>
#include <set>
#include <unordered_set>

#include "iropro/planner/sexpr.h"

namespace iropro {
namespace planner {

const char* supportedRequirements() { return ":strips :typing :negative-preconditions :equality"; }

namespace {

std::string quoted(std::string_view s) {
  if (s.size() > 60) return "'" + std::string(s.substr(0, 57)) + "...'";
  return "'" + std::string(s) + "'";
}

std::string describe(const SExpr& e) {
  if (e.isAtom()) return quoted(e.atom);
  if (e.items.empty()) return "an empty list '()'";
  if (e.items[0].isAtom()) return "a list starting with " + quoted(e.items[0].atom);
  return "a list";
}

bool isKeyword(const SExpr& e, const char* key) { return e.isWord(key); }

/// Shared by the domain and problem readers: errors with the source name, name checks, typed lists.
class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(SourcePos pos, const std::string& message) const { throw ParseError(source_, pos, message); }
  void warn(std::vector<std::string>& out, SourcePos pos, const std::string& message) const {
    out.push_back(formatWarning(source_, pos, message));
  }

  /// A name: not a list, not a variable or keyword.
  std::string_view name(const SExpr& e, const std::string& what) const {
    if (!e.isAtom()) fail(e.pos, "expected " + what + ", got " + describe(e));
    const char c = e.atom[0];
    if (c == '?' || c == ':' || e.atom == "-") fail(e.pos, "expected " + what + ", got " + quoted(e.atom));
    return e.atom;
  }
  std::string_view variable(const SExpr& e, const std::string& what) const {
    if (!e.isAtom()) fail(e.pos, "expected " + what + ", got " + describe(e));
    if (e.atom[0] != '?' || e.atom.size() < 2)
      fail(e.pos, "expected " + what + " (a name starting with '?'), got " + quoted(e.atom));
    return e.atom;
  }

  /// `(define (KIND NAME) body...)`: returns the body's index range start (2) and the name.
  const SExpr& defineForm(const std::vector<SExpr>& forms, const char* kind, std::string& name) const {
    if (forms.empty())
      fail(SourcePos{1, 1}, std::string("the text is empty: expected (define (") + kind + " NAME) ...)");
    if (forms.size() > 1)
      fail(forms[1].pos, std::string("unexpected text after the end of (define (") + kind +
                             " ...)): is a '(' missing earlier, or a ')' too many?");
    const SExpr& f = forms[0];
    if (f.items.empty() || !isKeyword(f.items[0], "define"))
      fail(f.pos, std::string("expected (define (") + kind + " NAME) ...), got " + describe(f));
    if (f.items.size() < 2 || !f.items[1].is_list || f.items[1].items.empty())
      fail(f.items.size() < 2 ? f.end : f.items[1].pos, std::string("expected (") + kind + " NAME) after 'define'");
    const SExpr& header = f.items[1];
    if (!isKeyword(header.items[0], kind)) {
      std::string got = header.items[0].isAtom() ? std::string(header.items[0].atom) : "a list";
      std::string hint;
      if (equalsIgnoreCase(got, "problem")) hint = ": this looks like a problem, not a domain";
      if (equalsIgnoreCase(got, "domain")) hint = ": this looks like a domain, not a problem";
      fail(header.items[0].pos, std::string("expected (") + kind + " NAME), got (" + got + " ...)" + hint);
    }
    if (header.items.size() != 2) fail(header.pos, std::string("expected (") + kind + " NAME) with exactly one name");
    name = std::string(this->name(header.items[1], std::string("the ") + kind + " name"));
    return f;
  }

  /// Requirement flags; the unsupported ones are errors.
  void requirements(const SExpr& sec, std::vector<std::string>& out) const {
    static const char* const kOk[] = {":strips", ":typing", ":negative-preconditions", ":equality"};
    for (size_t i = 1; i < sec.items.size(); ++i) {
      const SExpr& r = sec.items[i];
      if (!r.isAtom() || r.atom[0] != ':')
        fail(r.pos, "expected a requirement flag such as :strips, got " + describe(r));
      bool ok = false;
      for (const char* k : kOk) ok = ok || r.isWord(k);
      if (!ok)
        fail(r.pos, "requirement " + quoted(r.atom) + " is not supported; iropro_ff reads " + supportedRequirements());
      out.push_back(lowerCase(r.atom));
    }
  }

  /// A type expression: `name` or `(either a b ...)`, resolved against `types`.
  std::vector<int> typeExpr(const SExpr& e, const TypeHierarchy& types) const {
    std::vector<int> out;
    if (e.isAtom()) {
      int t = types.find(std::string(name(e, "a type name")));
      if (t < 0) fail(e.pos, "unknown type " + quoted(e.atom));
      out.push_back(t);
      return out;
    }
    if (e.items.empty() || !isKeyword(e.items[0], "either"))
      fail(e.pos, "expected a type name or (either TYPE ...), got " + describe(e));
    if (e.items.size() < 2) fail(e.pos, "(either ...) needs at least one type");
    for (size_t i = 1; i < e.items.size(); ++i) {
      const SExpr& t = e.items[i];
      int id = types.find(std::string(name(t, "a type name inside (either ...)")));
      if (id < 0) fail(t.pos, "unknown type " + quoted(t.atom));
      if (std::find(out.begin(), out.end(), id) == out.end()) out.push_back(id);
    }
    return out;
  }

  struct TypedItem {
    std::string_view name;
    SourcePos pos;
    std::vector<int> types;
  };

  /// `a b - t c - (either u v) d`: untyped trailing items are of type object.
  std::vector<TypedItem> typedList(const std::vector<SExpr>& items, size_t from, const std::string& what,
                                   bool variables, const TypeHierarchy& types, bool* used_typing) const {
    std::vector<TypedItem> out;
    size_t pending = 0;  // items in `out` still without a type
    for (size_t i = from; i < items.size(); ++i) {
      const SExpr& e = items[i];
      if (e.isAtom() && e.atom == "-") {
        if (pending == 0) fail(e.pos, "'-' with no " + what + " before it");
        if (i + 1 >= items.size()) fail(e.pos, "expected a type after '-'");
        std::vector<int> t = typeExpr(items[i + 1], types);
        for (size_t k = out.size() - pending; k < out.size(); ++k) out[k].types = t;
        pending = 0;
        if (used_typing) *used_typing = true;
        ++i;
        continue;
      }
      TypedItem item;
      item.name = variables ? variable(e, "a " + what) : name(e, "a " + what);
      item.pos = e.pos;
      out.push_back(item);
      ++pending;
    }
    for (size_t k = out.size() - pending; k < out.size(); ++k) out[k].types = {types.objectType()};
    return out;
  }

 protected:
  const std::string& source_;
};

constexpr size_t kMaxLiterals = 30000;

const char* const kUnsupportedConnectives[] = {"or", "imply", "exists", "forall", "when"};

bool isUnsupportedConnective(const SExpr& head) {
  for (const char* c : kUnsupportedConnectives)
    if (head.isWord(c)) return true;
  return false;
}

// ----------------------------------------------------------------------------------------------
class DomainReader : public Reader {
 public:
  DomainReader(const std::string& source, Domain& d) : Reader(source), d_(d) {}

  void read(std::string_view text) {
    std::vector<SExpr> forms = readSExprs(text, source_);
    const SExpr& def = defineForm(forms, "domain", d_.name);
    d_.source = source_;
    // Sections may come in any order; they are read in dependency order.
    const SExpr* reqs = nullptr;
    const SExpr* types = nullptr;
    const SExpr* constants = nullptr;
    const SExpr* predicates = nullptr;
    std::vector<const SExpr*> actions;
    for (size_t i = 2; i < def.items.size(); ++i) {
      const SExpr& sec = def.items[i];
      if (!sec.is_list || sec.items.empty() || !sec.items[0].isAtom())
        fail(sec.pos, "expected a domain section such as (:predicates ...) or (:action ...), got " + describe(sec));
      const SExpr& key = sec.items[0];
      auto once = [&](const SExpr*& slot) {
        if (slot)
          fail(key.pos,
               "section " + quoted(key.atom) + " appears twice (first at line " + std::to_string(slot->pos.line) + ")");
        slot = &sec;
      };
      if (isKeyword(key, ":requirements")) once(reqs);
      else if (isKeyword(key, ":types")) once(types);
      else if (isKeyword(key, ":constants")) once(constants);
      else if (isKeyword(key, ":predicates")) once(predicates);
      else if (isKeyword(key, ":action")) actions.push_back(&sec);
      else if (isKeyword(key, ":functions"))
        fail(key.pos,
             "numeric fluents (:functions) are not supported; iropro_ff reads " + std::string(supportedRequirements()));
      else if (isKeyword(key, ":derived") || isKeyword(key, ":durative-action"))
        fail(key.pos, "section " + quoted(key.atom) + " is not supported; iropro_ff reads " +
                          std::string(supportedRequirements()));
      else
        fail(key.pos, "unknown domain section " + quoted(key.atom) +
                          "; expected :requirements, :types, :constants, :predicates or :action");
    }
    if (reqs) requirements(*reqs, d_.requirements);
    if (types) readTypes(*types);
    int cyc = d_.types.finalize();
    if (cyc >= 0) fail(d_.types.pos(cyc), "the type hierarchy has a cycle through type " + quoted(d_.types.name(cyc)));
    if (constants) readConstants(*constants);
    if (predicates) readPredicates(*predicates);
    for (const SExpr* a : actions) readAction(*a);
    warnUndeclared(":typing", used_typing_, typing_pos_, "types");
    warnUndeclared(":negative-preconditions", used_negation_, negation_pos_, "negative preconditions");
    warnUndeclared(":equality", used_equality_, equality_pos_, "equality '='");
  }

 private:
  void warnUndeclared(const char* flag, bool used, SourcePos pos, const char* what) {
    if (!used) return;
    if (std::find(d_.requirements.begin(), d_.requirements.end(), flag) != d_.requirements.end()) return;
    warn(d_.warnings, pos, std::string("the domain uses ") + what + " but does not declare " + flag);
  }

  void readTypes(const SExpr& sec) {
    used_typing_ = true;
    typing_pos_ = sec.pos;
    std::map<int, SourcePos> declared;
    const auto& items = sec.items;
    std::vector<std::pair<int, SourcePos>> pending;
    auto declare = [&](int parent) {
      for (auto& [t, pos] : pending) {
        auto it = declared.find(t);
        if (it != declared.end())
          fail(pos, "type " + quoted(d_.types.name(t)) + " is declared twice (first at line " +
                        std::to_string(it->second.line) + ")");
        declared[t] = pos;
        // `element position - element` lists the root as its own parent: it stays a root.
        if (parent < 0 || parent == t) continue;
        if (t == d_.types.objectType() && parent == t) continue;
        if (!d_.types.setParent(t, parent)) fail(pos, "type " + quoted(d_.types.name(t)) + " has two parents");
      }
      pending.clear();
    };
    for (size_t i = 1; i < items.size(); ++i) {
      const SExpr& e = items[i];
      if (e.isAtom() && e.atom == "-") {
        if (pending.empty()) fail(e.pos, "'-' with no type before it");
        if (i + 1 >= items.size()) fail(e.pos, "expected a parent type after '-'");
        const SExpr& p = items[i + 1];
        if (p.is_list) fail(p.pos, "a parent type must be a single name, not " + describe(p));
        int parent = d_.types.intern(std::string(name(p, "a parent type name")), p.pos);
        declare(parent);
        ++i;
        continue;
      }
      std::string_view n = name(e, "a type name");
      pending.emplace_back(d_.types.intern(std::string(n), e.pos), e.pos);
    }
    declare(-1);
  }

  void readConstants(const SExpr& sec) {
    for (auto& item : typedList(sec.items, 1, "constant name", false, d_.types, &used_typing_)) {
      std::string key = lowerCase(item.name);
      auto it = d_.constant_index.find(key);
      if (it != d_.constant_index.end())
        fail(item.pos, "constant " + quoted(item.name) + " is declared twice (first at line " +
                           std::to_string(d_.constants[it->second].pos.line) + ")");
      d_.constant_index.emplace(key, int(d_.constants.size()));
      ObjectDecl o;
      o.name = std::string(item.name);
      o.types = item.types;
      o.pos = item.pos;
      o.is_constant = true;
      d_.constants.push_back(std::move(o));
    }
  }

  void readPredicates(const SExpr& sec) {
    for (size_t i = 1; i < sec.items.size(); ++i) {
      const SExpr& p = sec.items[i];
      if (!p.is_list || p.items.empty())
        fail(p.pos, "expected a predicate declaration such as (on ?x - object ?y - element), got " + describe(p));
      std::string_view n = name(p.items[0], "a predicate name");
      if (n == "=") fail(p.items[0].pos, "'=' is built in and cannot be declared as a predicate");
      std::string key = lowerCase(n);
      auto it = d_.predicate_index.find(key);
      if (it != d_.predicate_index.end())
        fail(p.items[0].pos, "predicate " + quoted(n) + " is declared twice (first at line " +
                                 std::to_string(d_.predicates[it->second].pos.line) + ")");
      PredicateDecl decl;
      decl.name = std::string(n);
      decl.pos = p.items[0].pos;
      std::set<std::string> seen;
      for (auto& item : typedList(p.items, 1, "parameter", true, d_.types, &used_typing_)) {
        // logistics00 declares (in ?obj ?obj): the names only document the predicate, so a
        // repeated one is harmless and gets a warning, not an error.
        if (!seen.insert(lowerCase(item.name)).second)
          warn(d_.warnings, item.pos, "parameter " + quoted(item.name) + " appears twice in predicate " + quoted(n));
        decl.param_names.emplace_back(item.name);
        decl.param_types.push_back(item.types);
      }
      d_.predicate_index.emplace(key, int(d_.predicates.size()));
      d_.predicates.push_back(std::move(decl));
    }
  }

  struct ActionContext {
    ActionSchema* schema;
    std::unordered_map<std::string, int> params;
  };

  Term term(const SExpr& e, const ActionContext& ctx) const {
    if (e.is_list) fail(e.pos, "expected a variable or a constant, got " + describe(e));
    Term t;
    if (e.atom[0] == '?') {
      auto it = ctx.params.find(lowerCase(e.atom));
      if (it == ctx.params.end()) {
        std::string known;
        for (const auto& p : ctx.schema->param_names) known += (known.empty() ? "" : " ") + p;
        fail(e.pos, "unknown variable " + quoted(e.atom) + " in action " + quoted(ctx.schema->name) +
                        (known.empty() ? " (it has no parameters)" : " (its parameters: " + known + ")"));
      }
      t.is_variable = true;
      t.index = it->second;
      return t;
    }
    std::string_view n = name(e, "a variable or a constant");
    int c = d_.findConstant(std::string(n));
    if (c < 0)
      fail(e.pos, "unknown constant " + quoted(n) + " (a domain can only name objects declared in its :constants)");
    t.index = c;
    return t;
  }

  LiftedLiteral atom(const SExpr& e, const ActionContext& ctx, bool in_effect) {
    const SExpr& head = e.items[0];
    LiftedLiteral lit;
    lit.pos = e.pos;
    if (head.isAtom() && head.atom == "=") {
      if (in_effect) fail(head.pos, "an effect cannot be an equality (= ...)");
      if (e.items.size() != 3) fail(e.pos, "(= ...) takes 2 arguments, got " + std::to_string(e.items.size() - 1));
      used_equality_ = true;
      if (equality_pos_.line == 0) equality_pos_ = e.pos;
    } else {
      std::string_view n = name(head, "a predicate name");
      lit.predicate = d_.findPredicate(std::string(n));
      if (lit.predicate < 0) fail(head.pos, "unknown predicate " + quoted(n));
      const PredicateDecl& p = d_.predicates[lit.predicate];
      if (int(e.items.size()) - 1 != p.arity())
        fail(e.pos, "predicate " + quoted(p.name) + " takes " + std::to_string(p.arity()) + " argument" +
                        (p.arity() == 1 ? "" : "s") + ", got " + std::to_string(e.items.size() - 1));
    }
    for (size_t i = 1; i < e.items.size(); ++i) lit.args.push_back(term(e.items[i], ctx));
    // Only preconditions are checked: an effect outside the predicate's types is harmless.
    if (!lit.isEquality() && !in_effect) {
      const PredicateDecl& p = d_.predicates[lit.predicate];
      for (int k = 0; k < p.arity(); ++k) {
        const Term& t = lit.args[k];
        const std::vector<int>& have = t.is_variable ? ctx.schema->param_types[t.index] : d_.constants[t.index].types;
        if (!d_.types.overlaps(have, p.param_types[k]))
          warn(d_.warnings, e.items[k + 1].pos,
               "in action " + quoted(ctx.schema->name) + ": " + quoted(e.items[k + 1].atom) + " is a " +
                   d_.types.describe(have) + " but argument " + std::to_string(k + 1) + " of " + quoted(p.name) +
                   " is a " + d_.types.describe(p.param_types[k]) + ", so this literal never holds for it");
      }
    }
    return lit;
  }

  /// A conjunction of literals (nested `and` allowed); `what` is "precondition" or "effect".
  void conjunction(const SExpr& e, const ActionContext& ctx, bool in_effect, std::vector<LiftedLiteral>& out) {
    const char* what = in_effect ? "effect" : "precondition";
    if (!e.is_list)
      fail(e.pos, std::string("expected a ") + what + " such as (and (on ?x ?y) (not (clear ?y))), got " + describe(e));
    if (e.items.empty()) return;
    const SExpr& head = e.items[0];
    if (head.is_list)
      fail(head.pos, std::string("expected a predicate name, 'and' or 'not' at the start of this ") + what +
                         " list, got a list: is an 'and' missing?");
    if (head.isWord("and")) {
      for (size_t i = 1; i < e.items.size(); ++i) conjunction(e.items[i], ctx, in_effect, out);
      return;
    }
    if (head.isWord("not")) {
      if (e.items.size() != 2 || !e.items[1].is_list || e.items[1].items.empty() || e.items[1].items[0].is_list)
        fail(e.pos, "expected (not (PREDICATE ARGS...))");
      const SExpr& inner = e.items[1];
      if (inner.items[0].isWord("and") || inner.items[0].isWord("not") || isUnsupportedConnective(inner.items[0]))
        fail(inner.items[0].pos, "only a single atom can be negated: (not (PREDICATE ARGS...))");
      LiftedLiteral lit = atom(inner, ctx, in_effect);
      lit.negated = true;
      lit.pos = e.pos;
      if (!in_effect && !lit.isEquality()) {
        used_negation_ = true;
        if (negation_pos_.line == 0) negation_pos_ = e.pos;
      }
      out.push_back(std::move(lit));
      return;
    }
    if (isUnsupportedConnective(head))
      fail(head.pos, quoted(head.atom) + " is not supported: iropro_ff reads STRIPS " + what +
                         "s, conjunctions of literals (" + supportedRequirements() + ")");
    out.push_back(atom(e, ctx, in_effect));
  }

  void readAction(const SExpr& sec) {
    ActionSchema a;
    a.pos = sec.pos;
    if (sec.items.size() < 2) fail(sec.end, "expected an action name after :action");
    a.name = std::string(name(sec.items[1], "an action name"));
    std::string key = lowerCase(a.name);
    auto dup = d_.action_index.find(key);
    if (dup != d_.action_index.end())
      fail(sec.items[1].pos, "action " + quoted(a.name) + " is declared twice (first at line " +
                                 std::to_string(d_.actions[dup->second].pos.line) + ")");
    const SExpr* params = nullptr;
    const SExpr* pre = nullptr;
    const SExpr* eff = nullptr;
    for (size_t i = 2; i < sec.items.size(); i += 2) {
      const SExpr& k = sec.items[i];
      const SExpr** slot = nullptr;
      if (k.isWord(":parameters")) slot = &params;
      else if (k.isWord(":precondition")) slot = &pre;
      else if (k.isWord(":effect")) slot = &eff;
      if (!slot)
        fail(k.pos,
             "in action " + quoted(a.name) + ": expected :parameters, :precondition or :effect, got " + describe(k));
      if (*slot) fail(k.pos, "in action " + quoted(a.name) + ": " + quoted(k.atom) + " appears twice");
      if (i + 1 >= sec.items.size())
        fail(k.pos, "in action " + quoted(a.name) + ": " + quoted(k.atom) + " has no value");
      *slot = &sec.items[i + 1];
    }
    ActionContext ctx{&a, {}};
    if (params) {
      if (!params->is_list)
        fail(params->pos, "in action " + quoted(a.name) + ": expected a parameter list such as (?x - cube), got " +
                              describe(*params));
      for (auto& item : typedList(params->items, 0, "parameter", true, d_.types, &used_typing_)) {
        std::string pk = lowerCase(item.name);
        if (ctx.params.count(pk))
          fail(item.pos, "in action " + quoted(a.name) + ": parameter " + quoted(item.name) + " appears twice");
        ctx.params.emplace(pk, a.numParams());
        a.param_names.emplace_back(item.name);
        a.param_types.push_back(item.types);
      }
    }
    if (pre) conjunction(*pre, ctx, false, a.precondition);
    if (eff) conjunction(*eff, ctx, true, a.effect);
    // The search keeps per-operator counters in 16 bits.
    if (a.precondition.size() > kMaxLiterals || a.effect.size() > kMaxLiterals)
      fail(a.pos, "action " + quoted(a.name) + " has more than " + std::to_string(kMaxLiterals) +
                      " precondition or effect literals");
    d_.action_index.emplace(key, int(d_.actions.size()));
    d_.actions.push_back(std::move(a));
  }

  Domain& d_;
  bool used_typing_ = false, used_negation_ = false, used_equality_ = false;
  SourcePos typing_pos_, negation_pos_, equality_pos_;
};

// ----------------------------------------------------------------------------------------------
class ProblemReader : public Reader {
 public:
  ProblemReader(const std::string& source, LiftedTask& t) : Reader(source), t_(t), d_(*t.domain) {}

  void read(std::string_view text) {
    std::vector<SExpr> forms = readSExprs(text, source_);
    const SExpr& def = defineForm(forms, "problem", t_.problem_name);
    t_.problem_source = source_;
    t_.warnings = d_.warnings;
    const SExpr* dom = nullptr;
    const SExpr* reqs = nullptr;
    const SExpr* objects = nullptr;
    const SExpr* init = nullptr;
    const SExpr* goal = nullptr;
    for (size_t i = 2; i < def.items.size(); ++i) {
      const SExpr& sec = def.items[i];
      if (!sec.is_list || sec.items.empty() || !sec.items[0].isAtom())
        fail(sec.pos,
             "expected a problem section such as (:objects ...), (:init ...) or (:goal ...), got " + describe(sec));
      const SExpr& key = sec.items[0];
      const SExpr** slot = nullptr;
      if (isKeyword(key, ":domain")) slot = &dom;
      else if (isKeyword(key, ":requirements")) slot = &reqs;
      else if (isKeyword(key, ":objects")) slot = &objects;
      else if (isKeyword(key, ":init")) slot = &init;
      else if (isKeyword(key, ":goal")) slot = &goal;
      else if (isKeyword(key, ":metric") || isKeyword(key, ":constraints"))
        fail(key.pos, "section " + quoted(key.atom) + " is not supported; iropro_ff reads " +
                          std::string(supportedRequirements()));
      else
        fail(key.pos, "unknown problem section " + quoted(key.atom) + "; expected :domain, :objects, :init or :goal");
      if (*slot)
        fail(key.pos, "section " + quoted(key.atom) + " appears twice (first at line " +
                          std::to_string((*slot)->pos.line) + ")");
      *slot = &sec;
    }
    if (dom) {
      if (dom->items.size() != 2) fail(dom->pos, "expected (:domain NAME)");
      std::string_view n = name(dom->items[1], "the domain name");
      if (!equalsIgnoreCase(n, d_.name))
        warn(t_.warnings, dom->items[1].pos,
             "the problem is for domain " + quoted(n) + " but the domain is " + quoted(d_.name));
    }
    if (reqs) {
      std::vector<std::string> ignored;
      requirements(*reqs, ignored);
    }
    t_.objects = d_.constants;
    t_.object_index = d_.constant_index;
    if (objects) readObjects(*objects);
    t_.computeMembership();
    if (init) readInit(*init);
    if (!goal) fail(def.end, "the problem has no (:goal ...) section");
    readGoal(*goal);
  }

 private:
  void readObjects(const SExpr& sec) {
    for (auto& item : typedList(sec.items, 1, "object name", false, d_.types, nullptr)) {
      std::string key = lowerCase(item.name);
      auto it = t_.object_index.find(key);
      if (it != t_.object_index.end()) {
        const ObjectDecl& first = t_.objects[it->second];
        if (first.is_constant && first.types == item.types) {
          warn(t_.warnings, item.pos,
               "object " + quoted(item.name) + " is already a constant of the domain; the repetition is ignored");
          continue;
        }
        fail(item.pos, std::string(first.is_constant ? "constant " : "object ") + quoted(item.name) +
                           " is declared twice (first at " + (first.is_constant ? d_.source + " " : "") + "line " +
                           std::to_string(first.pos.line) + ")");
      }
      t_.object_index.emplace(key, int(t_.objects.size()));
      ObjectDecl o;
      o.name = std::string(item.name);
      o.types = item.types;
      o.pos = item.pos;
      t_.objects.push_back(std::move(o));
    }
  }

  /// A ground atom (p a b) or (= a b); `where` is ":init" or ":goal" for messages.
  GroundAtom groundAtom(const SExpr& e, const char* where) const {
    if (!e.is_list || e.items.empty())
      fail(e.pos, std::string("expected a fact such as (on obj1 posA) in ") + where + ", got " + describe(e));
    const SExpr& head = e.items[0];
    GroundAtom a;
    if (head.isAtom() && head.atom == "=") {
      if (e.items.size() != 3) fail(e.pos, "(= ...) takes 2 arguments, got " + std::to_string(e.items.size() - 1));
    } else {
      std::string_view n = name(head, "a predicate name");
      a.predicate = d_.findPredicate(std::string(n));
      if (a.predicate < 0) fail(head.pos, "unknown predicate " + quoted(n));
      const PredicateDecl& p = d_.predicates[a.predicate];
      if (int(e.items.size()) - 1 != p.arity())
        fail(e.pos, "predicate " + quoted(p.name) + " takes " + std::to_string(p.arity()) + " argument" +
                        (p.arity() == 1 ? "" : "s") + ", got " + std::to_string(e.items.size() - 1));
    }
    for (size_t i = 1; i < e.items.size(); ++i) {
      const SExpr& x = e.items[i];
      if (x.is_list) fail(x.pos, "expected an object name, got " + describe(x));
      if (x.atom[0] == '?')
        fail(x.pos, std::string("facts in ") + where + " must be ground: " + quoted(x.atom) +
                        " is a variable, expected an object name");
      std::string_view n = name(x, "an object name");
      int o = t_.findObject(std::string(n));
      if (o < 0) fail(x.pos, "unknown object " + quoted(n) + " (declare it in :objects)");
      if (a.predicate >= 0) {
        const PredicateDecl& p = d_.predicates[a.predicate];
        const std::vector<int>& want = p.param_types[i - 1];
        if (!t_.objectFits(o, want))
          fail(x.pos, "object " + quoted(n) + " is a " + d_.types.describe(t_.objects[o].types) + ", but argument " +
                          std::to_string(i) + " of " + quoted(p.name) + " must be a " + d_.types.describe(want));
      }
      a.args.push_back(o);
    }
    return a;
  }

  void readInit(const SExpr& sec) {
    std::unordered_set<std::string> seen;
    for (size_t i = 1; i < sec.items.size(); ++i) {
      const SExpr& e = sec.items[i];
      if (e.is_list && !e.items.empty() && e.items[0].isWord("not")) {
        if (e.items.size() != 2) fail(e.pos, "expected (not (PREDICATE OBJECTS...))");
        GroundAtom a = groundAtom(e.items[1], ":init");
        if (a.predicate < 0) fail(e.items[1].pos, "equality (= ...) cannot be stated in :init");
        warn(t_.warnings, e.pos,
             "negated initial fact (not " + t_.atomText(a) +
                 ") ignored: under the closed world every fact not listed in :init is false");
        continue;
      }
      GroundAtom a = groundAtom(e, ":init");
      if (a.predicate < 0) fail(e.pos, "equality (= ...) cannot be stated in :init");
      std::string key(reinterpret_cast<const char*>(a.args.data()), a.args.size() * sizeof(int));
      key.append(reinterpret_cast<const char*>(&a.predicate), sizeof(int));
      if (seen.insert(key).second) t_.init.push_back(std::move(a));
    }
  }

  void goalLiteral(const SExpr& e) {
    if (!e.is_list) fail(e.pos, "expected a goal such as (and (on obj1 posB) (not (clear posA))), got " + describe(e));
    if (e.items.empty()) return;
    const SExpr& head = e.items[0];
    if (head.is_list) {
      // ((on a b) (on c d)): a bare list of facts one level down; read like the bare-list habit.
      warn(t_.warnings, e.pos, "the goal is a list of facts without (and ...); read as their conjunction");
      for (const SExpr& x : e.items) goalLiteral(x);
      return;
    }
    if (head.isWord("and")) {
      for (size_t i = 1; i < e.items.size(); ++i) goalLiteral(e.items[i]);
      return;
    }
    GroundLiteral lit;
    lit.pos = e.pos;
    if (head.isWord("not")) {
      if (e.items.size() != 2 || !e.items[1].is_list || e.items[1].items.empty() || e.items[1].items[0].is_list)
        fail(e.pos, "expected (not (PREDICATE OBJECTS...))");
      const SExpr& inner = e.items[1];
      if (inner.items[0].isWord("and") || inner.items[0].isWord("not") || isUnsupportedConnective(inner.items[0]))
        fail(inner.items[0].pos, "only a single fact can be negated: (not (PREDICATE OBJECTS...))");
      lit.atom = groundAtom(inner, ":goal");
      lit.negated = true;
    } else {
      if (isUnsupportedConnective(head))
        fail(head.pos, quoted(head.atom) + " is not supported: a goal is a conjunction of literals (" +
                           supportedRequirements() + ")");
      lit.atom = groundAtom(e, ":goal");
    }
    t_.goal.push_back(std::move(lit));
  }

  void readGoal(const SExpr& sec) {
    if (sec.items.size() < 2) fail(sec.end, "expected a goal after :goal, such as (and (on obj1 posB))");
    if (sec.items.size() == 2) {
      goalLiteral(sec.items[1]);
      return;
    }
    warn(t_.warnings, sec.items[1].pos, "the goal is a list of facts without (and ...); read as their conjunction");
    for (size_t i = 1; i < sec.items.size(); ++i) {
      const SExpr& e = sec.items[i];
      if (e.is_list && !e.items.empty() && e.items[0].is_list)
        fail(e.pos, "expected a goal fact such as (on obj1 posB), got a list of lists");
      goalLiteral(e);
    }
  }

  LiftedTask& t_;
  const Domain& d_;
};

}  // namespace

std::shared_ptr<Domain> PddlParser::parseDomain(std::string_view text, const std::string& source) const {
  auto d = std::make_shared<Domain>();
  DomainReader(source, *d).read(text);
  return d;
}

LiftedTask PddlParser::parseProblem(std::shared_ptr<const Domain> domain, std::string_view text,
                                    const std::string& source) const {
  LiftedTask t;
  t.domain = std::move(domain);
  ProblemReader(source, t).read(text);
  return t;
}

LiftedTask parseTask(std::string_view domain_text, const std::string& domain_source, std::string_view problem_text,
                     const std::string& problem_source) {
  PddlParser p;
  std::shared_ptr<const Domain> d = p.parseDomain(domain_text, domain_source);
  return p.parseProblem(d, problem_text, problem_source);
}

}  // namespace planner
}  // namespace iropro

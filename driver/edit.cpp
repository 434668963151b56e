// `splitgram edit G.sg -o OUT.sg`: the paper's editing operations (§5.5) on
// grammar text. Each edit changes the syntax tree of the grammar (or, for
// --replace, its text between declarations), the result is printed by the
// canonical printer, and it must check before it is written.
#include "driver/edit.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <ostream>

#include <fmt/format.h>

#include "compiler/ast/ast_print.h"
#include "compiler/check/check.h"
#include "compiler/parse/parse.h"
#include "driver/lots.h"
#include "runtime/interp/derive.h"
#include "runtime/export/export.h"

namespace sg {

namespace {

constexpr int kExitOk = 0, kExitGrammar = 1, kExitUsage = 2;

ast::Decl* FindDecl(ast::File& f, ast::DeclKind kind, const std::string& name) {
  for (ast::Decl& d : f.decls) {
    if (d.kind == kind && d.name == name) return &d;
  }
  return nullptr;
}

std::string Names(const ast::File& f, ast::DeclKind kind) {
  std::string s;
  for (const ast::Decl& d : f.decls) {
    if (d.kind == kind) s += (s.empty() ? "" : ", ") + d.name;
  }
  return s.empty() ? "none" : s;
}

bool SplitPair(const std::string& flag, const std::string& text, std::string& key, std::string& value, std::string& error) {
  size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    error = fmt::format("{} `{}` must be NAME=VALUE", flag, text);
    return false;
  }
  key = text.substr(0, eq);
  value = text.substr(eq + 1);
  return true;
}

bool ParseNumber(const std::string& text, double& v) {
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && std::isfinite(v);
}

// The new value for an attr, of the type its current value has.
bool NewValue(const ast::Decl& attr, const std::string& text, ast::ExprPtr& out, std::string& error) {
  const ast::Expr* now = attr.value.get();
  auto e = std::make_unique<ast::Expr>();
  e->span = now ? now->span : Span{};
  if (now && now->kind == ast::ExprKind::Bool) {
    if (text != "true" && text != "false") {
      error = fmt::format("--set {}: `{}` is not true or false", attr.name, text);
      return false;
    }
    e->kind = ast::ExprKind::Bool;
    e->boolean = text == "true";
  } else if (now && now->kind == ast::ExprKind::String) {
    e->kind = ast::ExprKind::String;
    e->text = text;
  } else {
    double v = 0;
    if (!ParseNumber(text, v)) {
      error = fmt::format("--set {}: `{}` is not a number", attr.name, text);
      return false;
    }
    e = ast::MakeNumber(v, now ? now->span : Span{});
    e->text = fmt::format("{}", v);
  }
  out = std::move(e);
  return true;
}

// The bounds of `@Range(min=, max=)` on a declaration, if it has them.
bool RangeOf(const ast::Decl& d, double& lo, double& hi) {
  for (const ast::Annotation& a : d.annotations) {
    if (a.name != "Range") continue;
    bool has_lo = false, has_hi = false;
    for (const ast::AnnotationArg& arg : a.args) {
      if (!arg.value || arg.value->kind != ast::ExprKind::Number) continue;
      if (arg.key == "min") lo = arg.value->number, has_lo = true;
      if (arg.key == "max") hi = arg.value->number, has_hi = true;
    }
    return has_lo && has_hi;
  }
  return false;
}

// --replace RULE=OTHER on the text: RULE's body becomes OTHER's (the paper's
// copy-paste: every instance of RULE derives OTHER's content).
bool ReplaceBody(const std::string& path, std::string& text, const std::string& spec, std::string& change, std::string& error) {
  std::string rule, other;
  if (!SplitPair("--replace", spec, rule, other, error)) return false;
  SourceManager sm;
  uint32_t id = sm.Add(path, text);
  DiagnosticEngine diags;
  ast::File f = Parse(sm, id, diags);
  ast::Decl* target = FindDecl(f, ast::DeclKind::Rule, rule);
  ast::Decl* source = FindDecl(f, ast::DeclKind::Rule, other);
  for (const auto& [name, d] : {std::pair{&rule, target}, std::pair{&other, source}}) {
    if (d == nullptr) {
      error = fmt::format("--replace: no rule `{}` (rules: {})", *name, Names(f, ast::DeclKind::Rule));
      return false;
    }
    if (!d->body || !d->body->span.valid()) {
      error = fmt::format("--replace: rule `{}` has no body to copy", *name);
      return false;
    }
  }
  if (target->params.size() != source->params.size()) {
    error = fmt::format("--replace: `{}` takes {} parameters and `{}` {}", rule, target->params.size(), other,
                        source->params.size());
    return false;
  }
  const Span t = target->body->span, s = source->body->span;
  std::string body = text.substr(s.begin, s.end - s.begin);
  text = text.substr(0, t.begin) + body + text.substr(t.end);
  change = fmt::format("rule {}: its body replaced by {}'s", rule, other);
  return true;
}

// The start rule: the one marked @StartRule, else the first rule.
ast::Decl* StartRule(ast::File& f) {
  ast::Decl* first = nullptr;
  for (ast::Decl& d : f.decls) {
    if (d.kind != ast::DeclKind::Rule) continue;
    if (!first) first = &d;
    for (const ast::Annotation& a : d.annotations) {
      if (a.name == "StartRule") return &d;
    }
  }
  return first;
}

ast::Annotation* FindAnnotation(ast::Decl& d, const std::string& name) {
  for (ast::Annotation& a : d.annotations) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

// The points of a `@StartLot("x,z ...")` (empty when it is not one).
std::vector<std::array<double, 2>> LotPoints(const ast::Annotation& a) {
  std::vector<std::array<double, 2>> out;
  if (a.args.size() != 1 || !a.args[0].value || a.args[0].value->kind != ast::ExprKind::String) return out;
  std::vector<geo::Vec3> pts;
  std::string error;
  if (!ParseLot(a.args[0].value->text, {}, pts, error)) return out;
  for (const geo::Vec3& p : pts) out.push_back({p.x, p.z});
  return out;
}

void WriteLot(ast::Annotation& a, const std::vector<geo::Vec3>& pts) {
  std::string text;
  for (const geo::Vec3& p : pts) text += fmt::format("{}{},{}", text.empty() ? "" : " ", p.x, p.z);
  auto e = std::make_unique<ast::Expr>();
  e->kind = ast::ExprKind::String;
  e->text = text;
  a.args.clear();
  a.args.push_back({"", std::move(e), {}});
  a.has_parens = true;
}

// --lot: the start rule's recorded lot (a grammar that records a box starts
// from the box; a lot would give it no height).
bool SetLot(ast::File& f, const std::string& text, std::string& change, std::string& error) {
  std::vector<geo::Vec3> pts;
  if (!ParseLot(text, {}, pts, error)) {
    error = "--lot: " + error;
    return false;
  }
  ast::Decl* start = StartRule(f);
  ast::Annotation* lot = start ? FindAnnotation(*start, "StartLot") : nullptr;
  if (!lot) {
    error = "--lot: the grammar records no lot (@StartLot); a grammar that starts from a box takes --scope";
    return false;
  }
  std::string before = lot->args.empty() || !lot->args[0].value ? "none" : lot->args[0].value->text;
  WriteLot(*lot, pts);
  change = fmt::format("start lot of {}: \"{}\" -> \"{}\"", start->name, before, lot->args[0].value->text);
  return true;
}

bool SetScope(ast::File& f, const std::string& text, std::string& change, std::string& error) {
  double v[3];
  bool ok = true;
  size_t from = 0;
  for (int k = 0; k < 3 && ok; ++k) {
    size_t x = k < 2 ? text.find('x', from) : text.size();
    ok = x != std::string::npos && ParseNumber(text.substr(from, x - from), v[k]) && v[k] >= 0 && v[k] <= 1e9;
    from = x + 1;
  }
  if (!ok) {
    error = fmt::format("--scope `{}` must be WxHxD, each between 0 and 1e9", text);
    return false;
  }
  ast::Decl* start = StartRule(f);
  if (!start) {
    error = "--scope: the grammar has no rule";
    return false;
  }
  // A grammar that records a lot gets that lot stretched to W x D, as
  // `derive --scope` would stretch it.
  if (ast::Annotation* lot = FindAnnotation(*start, "StartLot")) {
    ir::Program p;
    p.start_lot = LotPoints(*lot);
    if (p.start_lot.size() < 3) {
      error = "--scope: the grammar's @StartLot is not a lot";
      return false;
    }
    const std::string before = lot->args[0].value->text;
    WriteLot(*lot, ScopeStart(p, {v[0], v[1], v[2]}).footprint);
    change = fmt::format("start lot of {}: \"{}\" -> \"{}\" ({} wide, {} deep)", start->name, before, lot->args[0].value->text,
                         v[0], v[2]);
    return true;
  }
  ast::Annotation* scope = nullptr;
  for (ast::Annotation& a : start->annotations) {
    if (a.name == "StartScope") scope = &a;
  }
  std::string before = "none";
  if (!scope) {
    start->annotations.emplace_back();
    scope = &start->annotations.back();
    scope->name = "StartScope";
    scope->has_parens = true;
  } else {
    before.clear();
    for (const ast::AnnotationArg& arg : scope->args) {
      if (arg.value) before += (before.empty() ? "" : "x") + ast::PrintExpr(*arg.value);
    }
  }
  scope->args.clear();
  const char* keys[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    ast::ExprPtr n = ast::MakeNumber(v[k]);
    n->text = fmt::format("{}", v[k]);
    scope->args.push_back({keys[k], std::move(n), {}});
  }
  change = fmt::format("start scope of {}: {} -> {}", start->name, before, text);
  return true;
}

bool PlacesBody(const ast::Body& b, const std::string& rule);

bool PlacesPart(const ast::Part& p, const std::string& rule) {
  if (p.body && PlacesBody(*p.body, rule)) return true;
  for (const ast::Part& g : p.group) {
    if (PlacesPart(g, rule)) return true;
  }
  return false;
}

bool PlacesElements(const std::vector<ast::Element>& elements, const std::string& rule) {
  for (const ast::Element& e : elements) {
    if (e.kind == ast::ElementKind::Call && e.name == rule) return true;
    if (PlacesElements(e.children, rule)) return true;
    for (const ast::Part& p : e.parts) {
      if (PlacesPart(p, rule)) return true;
    }
  }
  return false;
}

bool PlacesBody(const ast::Body& b, const std::string& rule) {
  if (PlacesElements(b.elements, rule)) return true;
  for (const ast::Branch& br : b.branches) {
    if (br.body && PlacesBody(*br.body, rule)) return true;
  }
  return b.otherwise && PlacesBody(*b.otherwise, rule);
}

// repeat(axis, COUNT, step) { ... } elements whose block places `rule`, anywhere in a body.
void RepeatsInBody(ast::Body& b, const std::string& rule, std::vector<ast::Element*>& out);

void RepeatsInPart(ast::Part& p, const std::string& rule, std::vector<ast::Element*>& out) {
  if (p.body) RepeatsInBody(*p.body, rule, out);
  for (ast::Part& g : p.group) RepeatsInPart(g, rule, out);
}

void RepeatsInElements(std::vector<ast::Element>& elements, const std::string& rule, std::vector<ast::Element*>& out) {
  for (ast::Element& e : elements) {
    if (e.kind == ast::ElementKind::Call && e.name == "repeat" && e.has_block) {
      bool places = false;
      for (const ast::Part& p : e.parts) places |= PlacesPart(p, rule);
      if (places) out.push_back(&e);
    }
    RepeatsInElements(e.children, rule, out);
    for (ast::Part& p : e.parts) RepeatsInPart(p, rule, out);
  }
}

void RepeatsInBody(ast::Body& b, const std::string& rule, std::vector<ast::Element*>& out) {
  RepeatsInElements(b.elements, rule, out);
  for (ast::Branch& br : b.branches) {
    if (br.body) RepeatsInBody(*br.body, rule, out);
  }
  if (b.otherwise) RepeatsInBody(*b.otherwise, rule, out);
}

}  // namespace

int RunEdit(const EditArgs& a, std::ostream& out, std::ostream& err) {
  auto usage = [&](const std::string& why) {
    err << "splitgram edit: error: " << why << "\n";
    return kExitUsage;
  };
  if (a.output.empty()) return usage("give -o OUT.sg");
  if (a.set.empty() && a.scope.empty() && a.lot.empty() && a.count.empty() && a.replace.empty()) {
    return usage("nothing to change: give --set, --scope, --lot, --count or --replace");
  }
  std::string text, error;
  if (!ReadFile(a.grammar, text, error, 64ull << 20)) return usage(fmt::format("cannot read `{}`: {}", a.grammar, error));
  {
    SourceManager sm;
    uint32_t id = sm.Add(a.grammar, text);
    DiagnosticEngine diags;
    Parse(sm, id, diags);
    if (diags.has_errors()) {
      for (const Diagnostic& d : diags.diagnostics()) err << RenderText(d, sm, false);
      return kExitGrammar;
    }
  }
  std::vector<std::string> changes;
  for (const std::string& r : a.replace) {
    std::string change;
    if (!ReplaceBody(a.grammar, text, r, change, error)) return usage(error);
    changes.push_back(change);
  }
  SourceManager sm;
  uint32_t id = sm.Add(a.grammar, text);
  DiagnosticEngine diags;
  ast::File f = Parse(sm, id, diags);
  for (const std::string& s : a.set) {
    std::string name, value;
    if (!SplitPair("--set", s, name, value, error)) return usage(error);
    ast::Decl* attr = FindDecl(f, ast::DeclKind::Attr, name);
    if (!attr) return usage(fmt::format("--set: no attr `{}` (attrs: {})", name, Names(f, ast::DeclKind::Attr)));
    ast::ExprPtr v;
    if (!NewValue(*attr, value, v, error)) return usage(error);
    double lo = 0, hi = 0, x = 0;
    if (v->kind == ast::ExprKind::Number && RangeOf(*attr, lo, hi) && ParseNumber(value, x) && (x < lo || x > hi)) {
      err << fmt::format("splitgram edit: warning: {} = {} is outside its @Range [{}, {}]\n", name, value, lo, hi);
    }
    std::string before = attr->value ? ast::PrintExpr(*attr->value) : "(none)";
    attr->value = std::move(v);
    changes.push_back(fmt::format("attr {}: {} -> {}", name, before, ast::PrintExpr(*attr->value)));
  }
  if (!a.scope.empty()) {
    std::string change;
    if (!SetScope(f, a.scope, change, error)) return usage(error);
    changes.push_back(change);
  }
  if (!a.lot.empty()) {
    std::string change;
    if (!SetLot(f, a.lot, change, error)) return usage(error);
    changes.push_back(change);
  }
  for (const std::string& c : a.count) {
    std::string name, value;
    if (!SplitPair("--count", c, name, value, error)) return usage(error);
    double n = 0;
    if (!ParseNumber(value, n) || n < 0 || n != std::floor(n) || n > 1e6) {
      return usage(fmt::format("--count {}: `{}` is not a whole number of copies", name, value));
    }
    // An integer attr of that name, else the count of every repeat() that places the rule.
    std::vector<ast::Expr*> slots;
    std::vector<std::string> where;
    if (ast::Decl* attr = FindDecl(f, ast::DeclKind::Attr, name)) {
      if (!attr->value || attr->value->kind != ast::ExprKind::Number) {
        return usage(fmt::format("--count: attr `{}` is not a number", name));
      }
      slots.push_back(attr->value.get());
      where.push_back("attr " + name);
    } else {
      for (ast::Decl& d : f.decls) {
        if (d.kind != ast::DeclKind::Rule || !d.body) continue;
        std::vector<ast::Element*> reps;
        RepeatsInBody(*d.body, name, reps);
        for (ast::Element* r : reps) {
          ast::Expr* count = r->args.size() >= 2 ? r->args[1].value.get() : nullptr;
          if (!count) continue;
          if (count->kind == ast::ExprKind::Name) {
            ast::Decl* attr = FindDecl(f, ast::DeclKind::Attr, count->text);
            if (attr && attr->value && attr->value->kind == ast::ExprKind::Number) {
              slots.push_back(attr->value.get());
              where.push_back(fmt::format("attr {} (the repeat of {} in {})", count->text, name, d.name));
              continue;
            }
          }
          if (count->kind == ast::ExprKind::Number) {
            slots.push_back(count);
            where.push_back(fmt::format("the repeat of {} in {}", name, d.name));
          }
        }
      }
    }
    if (slots.empty()) {
      return usage(fmt::format("--count: no integer attr `{}` and no repeat() that places a rule `{}` with a count to set",
                               name, name));
    }
    for (size_t i = 0; i < slots.size(); ++i) {
      std::string before = ast::PrintExpr(*slots[i]);
      slots[i]->number = n;
      slots[i]->text = fmt::format("{}", n);
      changes.push_back(fmt::format("{}: {} -> {}", where[i], before, slots[i]->text));
    }
  }
  std::string edited = ast::Print(f, sm.file(id));
  // The edited grammar must check, as `splitgram check` would.
  DiagnosticEngine check;
  Compilation comp = CompileText(a.output, edited, check);
  if (check.has_errors() || comp.program == nullptr) {
    err << "splitgram edit: error: the edited grammar does not check; nothing was written:\n";
    for (const Diagnostic& d : check.diagnostics()) {
      if (d.severity == Severity::Error) err << RenderText(d, comp.sources, false);
    }
    return kExitGrammar;
  }
  if (!WriteFileAtomic(a.output, edited, error)) return usage(error);
  for (const std::string& c : changes) out << c << "\n";
  out << fmt::format("wrote {}\n", a.output);
  return kExitOk;
}

}  // namespace sg

// The checker, analyses over the whole program: the start rule and its
// annotations (@StartRule, @StartLot, @StartScope), the rule graph
// (unreachable rules, recursion that does not reduce), unused attrs and
// functions.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "compiler/base/project.h"
#include "compiler/check/cga_names.h"
#include "compiler/check/checker.h"
#include "compiler/ir/eval.h"
#include "compiler/stdlib/stdlib.h"

namespace sg::check {

void Checker::ChooseStartRule() {
  if (p_->rules.empty()) {
    bool declares = std::any_of(c_.files[0].decls.begin(), c_.files[0].decls.end(), [](const ast::Decl& d) {
      return d.kind == ast::DeclKind::Attr || d.kind == ast::DeclKind::Const || d.kind == ast::DeclKind::Function;
    });
    if (options_.library_ok && declares) {
      // A CityEngine library file: attrs, consts and functions to import.
      diags_.Emit(DiagKind::LibraryFile, Span{c_.files[0].file_id, 0, 0});
    } else {
      diags_.Emit(DiagKind::NoStartRule, Span{c_.files[0].file_id, 0, 0}, "the grammar has no rules");
    }
    return;
  }
  if (!options_.start_rule.empty()) {
    int r = p_->FindRule(options_.start_rule);
    if (r < 0) {
      diags_.Emit(DiagKind::NoStartRule, Span{},
                  fmt::format("start rule `{}` is not defined{}", options_.start_rule,
                              DidYouMean(options_.start_rule, NamesOf(rule_names_))));
      return;
    }
    p_->start_rule = static_cast<uint32_t>(r);
    return;
  }
  int marked = -1;
  for (size_t i = 0; i < rule_decls_.size(); ++i) {
    if (rule_decls_[i].second != 0) continue;
    for (const ast::Annotation& a : rule_decls_[i].first->annotations) {
      if (a.name == "StartRule") {
        if (marked >= 0) {
          Diagnostic& d = diags_.Emit(DiagKind::MultipleStartRules, a.span);
          d.labels.push_back({p_->rules[marked].span, "also marked here"});
        } else {
          marked = static_cast<int>(i);
        }
      }
    }
  }
  if (marked < 0) {
    // Without `@StartRule`, the first rule of the main file starts (CGA files
    // usually start with `Lot`).
    for (size_t i = 0; i < rule_decls_.size(); ++i) {
      if (rule_decls_[i].second == 0) {
        marked = static_cast<int>(i);
        break;
      }
    }
  }
  p_->start_rule = static_cast<uint32_t>(std::max(marked, 0));
  ReadStartAnnotations(*rule_decls_[p_->start_rule].first);
}

// `@StartScope(x=, y=, z=)` on the start rule records the start shape (the
// extractor writes it, so that a grammar reproduces its model with no
// flags); `@Extracted(name=value, ...)` records the parameters it came from.
void Checker::ReadStartAnnotations(const ast::Decl& d) {
  for (const ast::Annotation& an : d.annotations) {
    if (an.name == "StartLot") {
      ReadStartLot(an);
      continue;
    }
    if (an.name != "StartScope" && an.name != "Extracted") continue;
    std::array<double, 3> scope{0, 0, 0};
    bool ok = true;
    for (size_t k = 0; k < an.args.size(); ++k) {
      const ast::AnnotationArg& arg = an.args[k];
      double v = 0;
      const ast::Expr* e = arg.value.get();
      bool neg = false;
      if (e && e->kind == ast::ExprKind::Unary && e->op == ast::Op::Neg && !e->args.empty()) {
        neg = true;
        e = e->args[0].get();
      }
      if (e && e->kind == ast::ExprKind::String && an.name == "Extracted") {
        if (arg.key == "source") p_->extracted_source = e->text;
        continue;
      }
      if (!e || e->kind != ast::ExprKind::Number) {
        diags_.Emit(DiagKind::BadAnnotation, arg.span, fmt::format("`@{}` takes numbers", an.name));
        ok = false;
        continue;
      }
      v = neg ? -e->number : e->number;
      if (an.name == "Extracted") {
        p_->extracted_params.push_back({arg.key, v});
        continue;
      }
      int axis = arg.key == "x" ? 0 : arg.key == "y" ? 1 : arg.key == "z" ? 2 : arg.key.empty() && k < 3 ? int(k) : -1;
      if (axis < 0) {
        diags_.Emit(DiagKind::BadAnnotation, arg.span, "`@StartScope` takes x=, y= and z=");
        ok = false;
      } else if (!(v >= 0) || v > 1e9) {
        diags_.Emit(DiagKind::BadAnnotation, arg.span,
                    fmt::format("`@StartScope` sizes are between 0 and 1e9, not {}", v));
        ok = false;
      } else {
        scope[static_cast<size_t>(axis)] = v;
      }
    }
    if (an.name == "StartScope" && ok) p_->start_scope = scope;
  }
}

// `@StartLot("x,z x,z ...")`: the footprint the start rule was extracted on
// (at least 3 points, each coordinate a finite number within 1e9).
void Checker::ReadStartLot(const ast::Annotation& an) {
  const ast::Expr* e = an.args.size() == 1 ? an.args[0].value.get() : nullptr;
  if (!e || e->kind != ast::ExprKind::String) {
    diags_.Emit(DiagKind::BadAnnotation, an.args.empty() ? an.span : an.args[0].span,
                "`@StartLot` takes one string of points, \"x,z x,z ...\"");
    return;
  }
  std::vector<std::array<double, 2>> lot;
  std::string text = e->text;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    if (i >= text.size()) break;
    size_t end = text.find(' ', i);
    std::string point = text.substr(i, end == std::string::npos ? std::string::npos : end - i);
    i = end == std::string::npos ? text.size() : end;
    size_t comma = point.find(',');
    char* stop = nullptr;
    std::array<double, 2> xz{0, 0};
    bool ok = comma != std::string::npos && comma > 0;
    if (ok) {
      std::string a = point.substr(0, comma), b = point.substr(comma + 1);
      xz[0] = std::strtod(a.c_str(), &stop);
      ok = !a.empty() && *stop == 0;
      xz[1] = std::strtod(b.c_str(), &stop);
      ok = ok && !b.empty() && *stop == 0;
    }
    ok = ok && std::isfinite(xz[0]) && std::isfinite(xz[1]) && std::fabs(xz[0]) <= 1e9 && std::fabs(xz[1]) <= 1e9;
    if (!ok) {
      diags_.Emit(DiagKind::BadAnnotation, an.args[0].span,
                  fmt::format("`@StartLot` point `{}` is not x,z with finite numbers within 1e9", point));
      return;
    }
    lot.push_back(xz);
  }
  if (lot.size() < 3) {
    diags_.Emit(DiagKind::BadAnnotation, an.args[0].span,
                fmt::format("`@StartLot` needs at least 3 points, not {}", lot.size()));
    return;
  }
  p_->start_lot = std::move(lot);
}

void Checker::AnalyseRuleGraph() {
  if (p_->rules.empty()) {
    return;
  }
  size_t n = p_->rules.size();
  std::vector<bool> referenced(n, false), reachable(n, false);
  for (size_t r = 0; r < n; ++r) {
    for (const Edge& e : edges_[r]) {
      if (static_cast<size_t>(e.to) != r) referenced[e.to] = true;
    }
  }
  std::vector<int> work = {static_cast<int>(p_->start_rule)};
  reachable[p_->start_rule] = true;
  while (!work.empty()) {
    int r = work.back();
    work.pop_back();
    for (const Edge& e : edges_[r]) {
      if (!reachable[e.to]) {
        reachable[e.to] = true;
        work.push_back(e.to);
      }
    }
  }
  for (size_t r = 0; r < n; ++r) {
    if (rule_decls_[r].second != 0 || r == p_->start_rule) {
      continue;
    }
    if (!referenced[r]) {
      diags_.Emit(DiagKind::UnusedRule, p_->rules[r].span, p_->rules[r].name);
    } else if (!reachable[r]) {
      diags_.Emit(DiagKind::UnreachableRule, p_->rules[r].span, p_->rules[r].name, p_->rules[p_->start_rule].name);
    }
  }
  ReportNonReducingCycles();
}

// A cycle made only of calls outside split/comp/setback/repeat parts re-derives
// a shape of the same size for ever.
void Checker::ReportNonReducingCycles() {
  size_t n = p_->rules.size();
  std::vector<bool> reported(n, false);
  for (size_t start = 0; start < n; ++start) {
    // Search for a path of non-reducing edges from start back to start.
    std::vector<int> parent(n, -2);
    std::vector<int> work = {static_cast<int>(start)};
    parent[start] = -1;
    bool found = false;
    int last = -1;
    while (!work.empty() && !found) {
      int r = work.back();
      work.pop_back();
      for (const Edge& e : edges_[r]) {
        if (e.reducing) continue;
        if (static_cast<size_t>(e.to) == start) {
          found = true;
          last = r;
          break;
        }
        if (parent[e.to] == -2) {
          parent[e.to] = r;
          work.push_back(e.to);
        }
      }
    }
    if (!found || reported[start]) {
      continue;
    }
    std::vector<int> path;
    for (int r = last; r != -1; r = parent[r]) path.push_back(r);
    std::reverse(path.begin(), path.end());
    std::string chain;
    for (int r : path) {
      chain += p_->rules[r].name + " -> ";
      reported[r] = true;
    }
    chain += p_->rules[start].name;
    diags_.Emit(DiagKind::UnboundedRecursion, p_->rules[start].span, p_->rules[start].name, chain);
  }
}

void Checker::ReportUnusedValues() {
  for (size_t i = 0; i < attr_decls_.size(); ++i) {
    if (attr_decls_[i].second == 0 && attr_decls_[i].first->kind == ast::DeclKind::Const &&
        used_attrs_.count(static_cast<int>(i)) == 0) {
      diags_.Emit(DiagKind::UnusedAttr, p_->attrs[i].span, p_->attrs[i].name);
    }
  }
  for (size_t i = 0; i < function_decls_.size(); ++i) {
    if (function_decls_[i].second == 0 && used_functions_.count(static_cast<int>(i)) == 0) {
      diags_.Emit(DiagKind::UnusedAttr, p_->functions[i].span, p_->functions[i].name);
    }
  }
}

}  // namespace sg::check

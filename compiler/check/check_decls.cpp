// The checker, declarations: imports (files, the standard library, import
// arguments), the global names, parameters and locals, name lookup with
// suggestions, and the lowering of attrs (annotations, overrides from the
// importer, dependency order and cycles) and functions.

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

void Checker::LoadImports(uint32_t file_index, const std::string& prefix, std::vector<std::string> chain, int parent,
                          int import_decl) {
  int self_module = static_cast<int>(modules_.size());
  modules_.push_back({prefix, file_index, parent, import_decl});
  // By value: loading an import grows c_.files.
  const uint32_t importing_id = c_.files[file_index].file_id;
  const std::string own = c_.sources.file(importing_id).path();
  std::string self = own.rfind("std:", 0) == 0 ? own : Canonical(own);
  chain.push_back(self);
  for (size_t i = 0; i < c_.files[file_index].decls.size(); ++i) {
    const ast::Decl& d = c_.files[file_index].decls[i];
    if (d.kind != ast::DeclKind::Import) {
      continue;
    }
    if (d.text.empty()) {
      // The parser reported the import's missing path; what it would have
      // brought is not reported again.
      FailImport(prefix, d, self_module);
      continue;
    }
    // `std:name` names an embedded stdlib module; anything else is a path
    // the project resolves (compiler/base/project.h).
    bool stdlib = d.text.rfind("std:", 0) == 0;
    Project::Resolved where;
    if (!stdlib) {
      where = project_.Resolve(fs::path(own).parent_path().string(), d.text, Project::Kind::Import);
      if (!where.ok()) {
        Diagnostic& diag = diags_.Emit(DiagKind::ImportFailed, d.text_span, d.text, where.error);
        diag.hint = where.looked;
        FailImport(prefix, d, self_module);
        continue;
      }
    }
    std::string path = stdlib ? d.text : where.path;
    std::string canonical = stdlib ? d.text : Canonical(path);
    if (std::find(chain.begin(), chain.end(), canonical) != chain.end()) {
      std::string text;
      for (const std::string& p : chain) {
        text += fs::path(p).filename().string() + " -> ";
      }
      diags_.Emit(DiagKind::ImportCycle, d.text_span, text + fs::path(canonical).filename().string());
      FailImport(prefix, d, self_module);
      continue;
    }
    std::string content, error;
    bool loaded =
        stdlib ? StdlibText(d.text.substr(4), content, error) : ReadFile(path, content, error, options_.max_file_bytes);
    if (!loaded) {
      diags_.Emit(DiagKind::ImportFailed, d.text_span, d.text, error);
      FailImport(prefix, d, self_module);
      continue;
    }
    DecodedSource decoded = DecodeSourceText(content);
    uint32_t id = c_.sources.Add(path, std::move(content));
    ReportEncoding(id, decoded, diags_);
    c_.import_files[{importing_id, d.text}] = id;
    c_.files.push_back(Parse(c_.sources, id, diags_, options_.parse_limits));
    uint32_t index = static_cast<uint32_t>(c_.files.size() - 1);
    std::string sub = d.name.empty() ? prefix : prefix + d.name + ".";
    if (!d.name.empty()) {
      import_aliases_.insert(sub);
    }
    LoadImports(index, sub, chain, self_module, static_cast<int>(i));
  }
}

// A failed import is reported once, at the import: names through its
// prefix, or (an import without one) any undefined name in the importing
// file, are not reported again.
void Checker::FailImport(const std::string& prefix, const ast::Decl& d, int module) {
  if (d.name.empty()) {
    failed_merges_.insert(module);
  } else {
    failed_imports_.insert(prefix + d.name + ".");
  }
}

// True when an undefined name may come from an import that failed.
bool Checker::MayComeFromFailedImport(const std::string& name, const Module& mod) const {
  if (failed_merges_.count(static_cast<int>(&mod - modules_.data()))) return true;
  size_t dot = name.rfind('.');
  if (dot == std::string::npos) return false;
  std::string alias = name.substr(0, dot + 1);
  return failed_imports_.count(mod.prefix + alias) > 0 || failed_imports_.count(alias) > 0;
}

bool Checker::StdlibText(const std::string& name, std::string& text, std::string& error) {
  std::vector<std::string> names;
  for (const StdlibModule& m : StdlibModules()) {
    if (name == m.name) {
      text = m.text;
      return true;
    }
    names.push_back(m.name);
  }
  error = fmt::format("the stdlib has no module `{}` (it has {})", name, fmt::join(names, ", "));
  return false;
}

void Checker::Declare() {
  for (size_t m = 0; m < modules_.size(); ++m) {
    const Module& mod = modules_[m];
    // CGA's `style Name` starts a section that redefines attrs for that
    // style; splitgram derives the default style, so those are skipped.
    std::string style;
    for (const ast::Decl& d : c_.files[mod.file_index].decls) {
      std::string full = mod.prefix + d.name;
      if (!style.empty() && (d.kind == ast::DeclKind::Attr || d.kind == ast::DeclKind::Const)) {
        diags_.Emit(DiagKind::StyleAttr, d.name_span, d.name, style);
        continue;
      }
      switch (d.kind) {
        case ast::DeclKind::Attr:
        case ast::DeclKind::Const:
          DeclareOne(attr_names_, full, d, DiagKind::DuplicateAttr, [&] {
            ir::Attr a;
            a.name = full;
            a.is_const = d.kind == ast::DeclKind::Const;
            a.span = d.name_span;
            p_->attrs.push_back(std::move(a));
            attr_decls_.push_back({&d, m});
            return static_cast<int>(p_->attrs.size() - 1);
          });
          break;
        case ast::DeclKind::Function:
          DeclareOne(function_names_, full, d, DiagKind::DuplicateFunction, [&] {
            ir::Function f;
            f.name = full;
            f.span = d.name_span;
            for (const ast::Param& prm : d.params) f.params.push_back(prm.name);
            p_->functions.push_back(std::move(f));
            function_decls_.push_back({&d, m});
            return static_cast<int>(p_->functions.size() - 1);
          });
          break;
        case ast::DeclKind::Rule:
          DeclareOne(rule_names_, full, d, DiagKind::DuplicateRule, [&] {
            ir::Rule r;
            r.name = full;
            r.span = d.name_span;
            for (const ast::Param& prm : d.params) r.params.push_back(prm.name);
            r.self_symbol = AddSymbol(d.name, full, d.name_span);
            p_->rules.push_back(std::move(r));
            rule_decls_.push_back({&d, m});
            return static_cast<int>(p_->rules.size() - 1);
          });
          break;
        case ast::DeclKind::Style:
          if (d.name != "Default") {
            style = d.name;
            diags_.Emit(DiagKind::IgnoredDeclaration, d.span, fmt::format("style `{}`", d.name));
          } else {
            style.clear();
          }
          break;
        case ast::DeclKind::Version:
        case ast::DeclKind::Import:
          break;
      }
      CheckParams(d);
    }
  }
}

void Checker::CheckParams(const ast::Decl& d) {
  std::set<std::string> seen;
  for (const ast::Param& p : d.params) {
    if (!seen.insert(p.name).second) {
      diags_.Emit(DiagKind::DuplicateParam, p.span, p.name);
    }
  }
  for (const ast::LocalVar& v : d.locals) {
    if (!seen.insert(v.name).second) {
      diags_.Emit(DiagKind::DuplicateParam, v.span, v.name);
    }
  }
}

// The names a rule or function body sees as frame slots: its parameters,
// then its local variables (`with (...)`), in frame order.
const std::vector<ast::Param>* Checker::FrameNames(const ast::Decl& d) {
  if (d.locals.empty()) return &d.params;
  std::vector<ast::Param>& names = frame_names_[&d];
  if (names.empty()) {
    names = d.params;
    for (const ast::LocalVar& v : d.locals) names.push_back({v.name, v.span});
  }
  return &names;
}

// Lowers `with (...)`: each local sees the parameters and the locals before it.
std::vector<ir::ExprPtr> Checker::LowerLocals(const ast::Decl& d, const Module& mod) {
  std::vector<ir::ExprPtr> out;
  std::vector<ast::Param> visible = d.params;
  for (const ast::LocalVar& v : d.locals) {
    ExprCtx ctx;
    ctx.mod = &mod;
    ctx.params = &visible;
    out.push_back(LowerExpr(*v.value, ctx));
    visible.push_back({v.name, v.span});
  }
  return out;
}

uint32_t Checker::AddSymbol(const std::string& name, const std::string& rule, Span span) {
  ir::Symbol s;
  s.name = name;
  s.rule = rule;
  s.span = span;
  if (span.valid()) {
    s.line = c_.sources.file(span.file).Locate(span.begin).line;
  }
  p_->symbols.push_back(std::move(s));
  return static_cast<uint32_t>(p_->symbols.size() - 1);
}

// Looks a name up in the module's scope, then (for qualified names) as given.
int Checker::Lookup(const std::unordered_map<std::string, DeclRef>& table, const std::string& name,
                    const Module& mod) const {
  auto it = table.find(mod.prefix + name);
  if (it != table.end()) {
    return it->second.index;
  }
  if (!mod.prefix.empty()) {
    it = table.find(name);
    if (it != table.end()) {
      return it->second.index;
    }
  }
  return -1;
}

// The overload of a rule or function that takes argc arguments, else the
// first one declared (whose arity the caller then reports).
int Checker::LookupArity(const std::unordered_map<std::string, DeclRef>& table, const std::string& name, size_t argc,
                         const Module& mod, bool rules) const {
  int first = Lookup(table, name, mod);
  if (first < 0) return first;
  size_t n = rules ? p_->rules[first].params.size() : p_->functions[first].params.size();
  if (n == argc) return first;
  int other = Lookup(table, fmt::format("{}/{}", name, argc), mod);
  return other >= 0 ? other : first;
}

const ast::Decl* Checker::DeclOf(int index, ast::DeclKind kind) const {
  const auto& decls = kind == ast::DeclKind::Rule ? rule_decls_ : function_decls_;
  return index >= 0 && static_cast<size_t>(index) < decls.size() ? decls[index].first : nullptr;
}

std::vector<std::string> Checker::NamesOf(const std::unordered_map<std::string, DeclRef>& table) const {
  std::vector<std::string> names;
  for (auto& [k, v] : table) {
    if (k.find('/') == std::string::npos) names.push_back(k);
  }
  std::sort(names.begin(), names.end());
  return names;
}

void Checker::LowerAttrs() {
  // Consts first, in order, so later declarations can fold them.
  attr_deps_.resize(p_->attrs.size());
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < attr_decls_.size(); ++i) {
      const ast::Decl& d = *attr_decls_[i].first;
      bool is_const = d.kind == ast::DeclKind::Const;
      if ((pass == 0) != is_const) {
        continue;
      }
      ExprCtx ctx;
      ctx.mod = &modules_[attr_decls_[i].second];
      ctx.attr = static_cast<int>(i);
      ir::Attr& a = p_->attrs[i];
      a.init = LowerExpr(*d.value, ctx);
      if (!is_const) OverrideFromImporter(static_cast<int>(i), d, attr_decls_[i].second);
      a.type = a.init->type == Type::Error ? Type::Any : a.init->type;
      attr_types_[static_cast<int>(i)] = a.type;
      ApplyAnnotations(d, a);
    }
  }
  ReportAttrCycles();
}

// Whether a roof's `even` is given as anything but false (roofGable's
// fourth argument, roofHip's third); overhangs and the ridge edge are
// applied.
bool Checker::RoofExtrasSet(ir::OpKind op, const ir::Instr& in) {
  size_t i = op == ir::OpKind::RoofGable ? 3 : 2;
  if (i >= in.args.size() || in.args[i].value == nullptr) return false;
  const ir::Expr& v = *in.args[i].value;
  return v.op != ir::ExprOp::Const || v.constant.num != 0;
}

// CGA's import semantics: an attr of an imported file takes the value of the
// importing file's attr of the same name, unless the import protects it
// (`(name)`, or `()` for all) or sets it (`(name = expr)`, evaluated in the
// importing file).
void Checker::OverrideFromImporter(int attr, const ast::Decl& d, size_t module) {
  const Module& mod = modules_[module];
  if (mod.parent < 0) return;
  const Module& parent = modules_[static_cast<size_t>(mod.parent)];
  const ast::Decl& imp = c_.files[parent.file_index].decls[static_cast<size_t>(mod.import_decl)];
  bool protect = imp.has_import_args && imp.import_args.empty();
  for (const ast::ImportArg& arg : imp.import_args) {
    if (arg.name != d.name) continue;
    if (arg.value == nullptr) {
      protect = true;
      continue;
    }
    ExprCtx ctx;
    ctx.mod = &parent;
    ctx.attr = attr;
    p_->attrs[attr].init = LowerExpr(*arg.value, ctx);
    return;
  }
  if (protect) return;
  int source = Lookup(attr_names_, d.name, parent);
  if (source < 0 || source == attr || p_->attrs[source].is_const) return;
  auto ref = std::make_unique<ir::Expr>();
  ref->op = ir::ExprOp::Attr;
  ref->type = Type::Any;
  ref->index = static_cast<uint32_t>(source);
  ref->span = d.name_span;
  p_->attrs[attr].init = std::move(ref);
  attr_deps_[attr].push_back(source);
  used_attrs_.insert(source);
}

// Names in an import's `(...)` must be attrs of the imported file.
void Checker::CheckImportArgs() {
  for (size_t m = 0; m < modules_.size(); ++m) {
    const Module& mod = modules_[m];
    if (mod.parent < 0) continue;
    const Module& parent = modules_[static_cast<size_t>(mod.parent)];
    const ast::Decl& imp = c_.files[parent.file_index].decls[static_cast<size_t>(mod.import_decl)];
    for (const ast::ImportArg& arg : imp.import_args) {
      int a = Lookup(attr_names_, arg.name, mod);
      if (a < 0 || p_->attrs[a].is_const || attr_decls_[a].second != m) {
        diags_.Emit(DiagKind::ImportArgUnknown, arg.span, arg.name, imp.text);
      }
    }
  }
}

void Checker::ApplyAnnotations(const ast::Decl& d, ir::Attr& a) {
  ExprCtx ctx;
  ctx.mod = &modules_[0];
  for (const ast::Annotation& an : d.annotations) {
    if (an.name == "Range" && IsEnumerationRange(an)) {
      // CityEngine's old enumeration form, `@Range("a", "b", ...)`: the
      // values offered, as `@Enum` gives them today.
      for (const ast::AnnotationArg& arg : an.args) {
        ir::ExprPtr v = LowerExpr(*arg.value, ctx);
        if (IsConst(*v)) a.enum_values.push_back(v->constant);
      }
    } else if (an.name == "Range") {
      for (size_t k = 0; k < an.args.size(); ++k) {
        const ast::AnnotationArg& arg = an.args[k];
        ir::ExprPtr v = LowerExpr(*arg.value, ctx);
        std::string key = arg.key.empty() ? (k == 0 ? "min" : k == 1 ? "max" : "") : arg.key;
        if (key != "min" && key != "max") {
          continue;
        }
        if (!IsConst(*v) || v->type != Type::Float) {
          diags_.Emit(DiagKind::BadAnnotation, arg.span, "`@Range` bounds must be constant numbers");
          continue;
        }
        (key == "min" ? a.range_min : a.range_max) = v->constant.num;
      }
      if (a.range_min && a.range_max && *a.range_min > *a.range_max) {
        diags_.Emit(DiagKind::BadAnnotation, an.span,
                    fmt::format("`@Range` minimum {} is above its maximum {}", *a.range_min, *a.range_max));
      }
      if (a.init && IsConst(*a.init) && a.init->type == Type::Float &&
          ((a.range_min && a.init->constant.num < *a.range_min) ||
           (a.range_max && a.init->constant.num > *a.range_max))) {
        diags_.Emit(DiagKind::DefaultOutsideRange, d.value->span, a.init->constant.ToString(), a.name);
      }
    } else if (an.name == "Enum") {
      for (const ast::AnnotationArg& arg : an.args) {
        ir::ExprPtr v = LowerExpr(*arg.value, ctx);
        if (IsConst(*v)) {
          a.enum_values.push_back(v->constant);
        }
      }
    } else if (an.name == "Description") {
      if (!an.args.empty() && an.args[0].value->kind == ast::ExprKind::String) {
        a.description = an.args[0].value->text;
      }
    } else if (QuietAnnotations().count(an.name) == 0) {
      diags_.Emit(DiagKind::UnknownAnnotation, an.span, an.name);
    }
  }
}

// `@Range` listing values rather than bounds: any string, or more than two
// unnamed values.
bool Checker::IsEnumerationRange(const ast::Annotation& an) {
  size_t unnamed = 0;
  for (const ast::AnnotationArg& arg : an.args) {
    if (arg.value->kind == ast::ExprKind::String) return true;
    if (arg.key.empty()) ++unnamed;
  }
  return unnamed > 2;
}

void Checker::ReportAttrCycles() {
  // Depth-first search over attr -> attr dependencies; functions called from an
  // attr are not followed (they are evaluated lazily at derivation time).
  std::vector<int> state(p_->attrs.size(), 0);
  std::function<bool(int)> visit = [&](int a) {
    if (state[a] == 1) return true;
    if (state[a] == 2) return false;
    state[a] = 1;
    for (int dep : attr_deps_[a]) {
      if (visit(dep)) {
        if (state[a] == 1 && !cycle_reported_) {
          cycle_reported_ = true;
          diags_.Emit(DiagKind::CyclicDefinition, p_->attrs[a].span, p_->attrs[a].name);
        }
        state[a] = 2;
        return true;
      }
    }
    state[a] = 2;
    attr_order_.push_back(a);
    return false;
  };
  for (size_t a = 0; a < p_->attrs.size(); ++a) visit(static_cast<int>(a));
}

void Checker::LowerFunctions() {
  for (size_t i = 0; i < function_decls_.size(); ++i) {
    const ast::Decl& d = *function_decls_[i].first;
    ExprCtx ctx;
    ctx.mod = &modules_[function_decls_[i].second];
    ctx.params = FrameNames(d);
    ir::Function& f = p_->functions[i];
    f.locals = LowerLocals(d, *ctx.mod);
    f.body = LowerExpr(*d.value, ctx);
    f.result = f.body->type == Type::Error ? Type::Any : f.body->type;
  }
}

}  // namespace sg::check

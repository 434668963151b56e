#include "compiler/check/check.h"

#include <algorithm>
#include <deque>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "compiler/base/project.h"
#include "compiler/check/cga_names.h"
#include "compiler/ir/eval.h"
#include "compiler/stdlib/stdlib.h"

namespace sg {

namespace fs = std::filesystem;
using ir::Type;

namespace {

// weakly_canonical without exceptions: an odd path (too long, invalid) is
// compared as written rather than aborting the checker (found by fuzz_derive).
std::string Canonical(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(path, ec);
  return ec ? path : p.string();
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string DidYouMean(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(2, name.size() / 3) + 1;
  for (const std::string& c : candidates) {
    size_t d = EditDistance(name, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best.empty() ? std::string() : fmt::format("; did you mean `{}`?", best);
}

std::string Plural(int n, const char* word) { return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s"); }

std::string ArityText(int lo, int hi) {
  if (lo == hi) {
    return Plural(lo, "argument");
  }
  return fmt::format("{} to {} arguments", lo, hi);
}

struct Module {
  std::string prefix;
  uint32_t file_index = 0;
  // The module that imported this one and the index of its import
  // declaration there; -1 for the main file.
  int parent = -1;
  int import_decl = -1;
};

// Where a global name was declared, for duplicate reports.
struct DeclRef {
  int index = -1;
  Span span;
};

// Scope sizes known statically along x, y, z while lowering one sequence.
using KnownSize = std::array<std::optional<double>, 3>;

class Checker {
 public:
  Checker(Compilation& c, DiagnosticEngine& diags, const CheckOptions& options)
      : c_(c),
        diags_(diags),
        options_(options),
        project_(Project::Of(c.sources.file(c.files[0].file_id).path(), options.project)) {}

  void Run() {
    c_.program = std::make_unique<ir::Program>();
    p_ = c_.program.get();
    p_->main_file = c_.sources.file(c_.files[0].file_id).path();
    p_->project_root = project_.root();
    p_->allow_outside_project = project_.allow_outside();
    LoadImports(0, "", {});
    for (const ast::File& f : c_.files) {
      p_->file_dirs.push_back(fs::path(c_.sources.file(f.file_id).path()).parent_path().string());
    }
    Declare();
    CheckImportArgs();
    LowerAttrs();
    LowerFunctions();
    LowerRules();
    ChooseStartRule();
    AnalyseRuleGraph();
    // In a library (no rules) every value is there to be imported.
    if (!p_->rules.empty()) ReportUnusedValues();
  }

 private:
  // ---- Imports ---------------------------------------------------------------

  void LoadImports(uint32_t file_index, const std::string& prefix, std::vector<std::string> chain, int parent = -1,
                   int import_decl = -1) {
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
      bool loaded = stdlib ? StdlibText(d.text.substr(4), content, error)
                           : ReadFile(path, content, error, options_.max_file_bytes);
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
  void FailImport(const std::string& prefix, const ast::Decl& d, int module) {
    if (d.name.empty()) {
      failed_merges_.insert(module);
    } else {
      failed_imports_.insert(prefix + d.name + ".");
    }
  }

  // True when an undefined name may come from an import that failed.
  bool MayComeFromFailedImport(const std::string& name, const Module& mod) const {
    if (failed_merges_.count(static_cast<int>(&mod - modules_.data()))) return true;
    size_t dot = name.rfind('.');
    if (dot == std::string::npos) return false;
    std::string alias = name.substr(0, dot + 1);
    return failed_imports_.count(mod.prefix + alias) > 0 || failed_imports_.count(alias) > 0;
  }

  static bool StdlibText(const std::string& name, std::string& text, std::string& error) {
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

  // ---- Declarations -----------------------------------------------------------

  void Declare() {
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

  // CGA overloads rules and functions by parameter count (`Shape` and
  // `Shape(h)`): a second arity is keyed `name/N` (see LookupArity).
  template <typename Make>
  void DeclareOne(std::unordered_map<std::string, DeclRef>& table, const std::string& full, const ast::Decl& d,
                  DiagKind dup, Make make) {
    auto it = table.find(full);
    if (it != table.end() && d.kind != ast::DeclKind::Attr && d.kind != ast::DeclKind::Const) {
      const ast::Decl* first = DeclOf(it->second.index, d.kind);
      std::string key = fmt::format("{}/{}", full, d.params.size());
      if (first != nullptr && first->params.size() != d.params.size() && !table.count(key)) {
        table[key] = {make(), d.name_span};
        return;
      }
      if (table.count(key)) it = table.find(key);
    }
    if (it != table.end()) {
      Diagnostic& diag = diags_.Emit(dup, d.name_span, full);
      diag.labels.push_back({it->second.span, "first defined here"});
      return;
    }
    table[full] = {make(), d.name_span};
  }

  void CheckParams(const ast::Decl& d) {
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
  const std::vector<ast::Param>* FrameNames(const ast::Decl& d) {
    if (d.locals.empty()) return &d.params;
    std::vector<ast::Param>& names = frame_names_[&d];
    if (names.empty()) {
      names = d.params;
      for (const ast::LocalVar& v : d.locals) names.push_back({v.name, v.span});
    }
    return &names;
  }

  // Lowers `with (...)`: each local sees the parameters and the locals before it.
  std::vector<ir::ExprPtr> LowerLocals(const ast::Decl& d, const Module& mod) {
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

  uint32_t AddSymbol(const std::string& name, const std::string& rule, Span span) {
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

  // ---- Name lookup ------------------------------------------------------------

  // Looks a name up in the module's scope, then (for qualified names) as given.
  int Lookup(const std::unordered_map<std::string, DeclRef>& table, const std::string& name,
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
  int LookupArity(const std::unordered_map<std::string, DeclRef>& table, const std::string& name, size_t argc,
                  const Module& mod, bool rules) const {
    int first = Lookup(table, name, mod);
    if (first < 0) return first;
    size_t n = rules ? p_->rules[first].params.size() : p_->functions[first].params.size();
    if (n == argc) return first;
    int other = Lookup(table, fmt::format("{}/{}", name, argc), mod);
    return other >= 0 ? other : first;
  }

  const ast::Decl* DeclOf(int index, ast::DeclKind kind) const {
    const auto& decls = kind == ast::DeclKind::Rule ? rule_decls_ : function_decls_;
    return index >= 0 && static_cast<size_t>(index) < decls.size() ? decls[index].first : nullptr;
  }

  std::vector<std::string> NamesOf(const std::unordered_map<std::string, DeclRef>& table) const {
    std::vector<std::string> names;
    for (auto& [k, v] : table) {
      if (k.find('/') == std::string::npos) names.push_back(k);
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  // ---- Expressions ------------------------------------------------------------

  struct ExprCtx {
    const Module* mod = nullptr;
    const std::vector<ast::Param>* params = nullptr;
    // Index of the attr being lowered (for dependency tracking), or -1.
    int attr = -1;
  };

  ir::ExprPtr Poison(Span span) {
    auto e = std::make_unique<ir::Expr>();
    e->op = ir::ExprOp::Const;
    e->type = Type::Error;
    e->span = span;
    return e;
  }

  ir::ExprPtr Const(ir::Value v, Span span) {
    auto e = std::make_unique<ir::Expr>();
    e->op = ir::ExprOp::Const;
    e->type = v.type;
    e->constant = std::move(v);
    e->span = span;
    return e;
  }

  static bool IsConst(const ir::Expr& e) { return e.op == ir::ExprOp::Const && e.type != Type::Error; }
  static bool IsPoison(const ir::Expr& e) { return e.type == Type::Error; }
  static bool NumericType(Type t) { return t == Type::Float || t == Type::Bool || t == Type::Any; }

  ir::ExprPtr LowerExpr(const ast::Expr& e, ExprCtx& ctx) {
    switch (e.kind) {
      case ast::ExprKind::Error:
        return Poison(e.span);
      case ast::ExprKind::Number:
        return Const(ir::Value::Float(e.number), e.span);
      case ast::ExprKind::String:
        return Const(ir::Value::String(e.text), e.span);
      case ast::ExprKind::Bool:
        return Const(ir::Value::Bool(e.boolean), e.span);
      case ast::ExprKind::Name:
        return LowerName(e, ctx);
      case ast::ExprKind::Call:
        return LowerCall(e, ctx);
      case ast::ExprKind::Unary:
      case ast::ExprKind::Binary:
      case ast::ExprKind::Ternary:
        return LowerOperator(e, ctx);
      case ast::ExprKind::Array:
        return LowerArray(e, ctx);
      case ast::ExprKind::Index:
        return LowerIndex(e, ctx);
      case ast::ExprKind::Chance:
        return LowerChance(e, ctx);
      case ast::ExprKind::CompFunction:
        return LowerCompFunction(e, ctx);
    }
    return Poison(e.span);
  }

  // CGA's comp function `comp(fe) { street.front : 5 | all : 2 }`: a float
  // array, one value per face (f) or per edge of the first face (fe), each
  // from the first selector that takes it (0 when none does).
  ir::ExprPtr LowerCompFunction(const ast::Expr& e, ExprCtx& ctx) {
    if (e.text != "comp") {
      diags_.Emit(DiagKind::SyntaxError, e.name_span,
                  fmt::format("`{}(...) {{ ... }}` is not a function; only `comp(f|fe) {{ selector : value }}` is", e.text));
      return Poison(e.span);
    }
    const ast::Expr& what = *e.args[0];
    std::string word = what.kind == ast::ExprKind::Name ? what.text : std::string();
    if (word != "f" && word != "fe") {
      diags_.Emit(DiagKind::BadAxis, what.span, word.empty() ? "this" : word, "comp", "`f` or `fe`");
      return Poison(e.span);
    }
    auto x = std::make_unique<ir::Expr>();
    x->op = ir::ExprOp::CompValues;
    x->type = Type::FloatArray;
    x->index = word == "fe" ? 1 : 0;
    x->span = e.span;
    bool ok = true;
    for (size_t i = 1; i + 1 < e.args.size(); i += 2) {
      const ast::Expr& key = *e.args[i];
      ir::SelectorCase sc;
      bool named = key.kind == ast::ExprKind::Name;
      ir::OpKind as = word == "fe" ? ir::OpKind::Setback : ir::OpKind::Comp;
      if (!named || !SelectorOfWord(key.text, as, false, sc) || sc.selector == ir::Selector::Remainder) {
        ReportBadSelector(as, &key, key.span);
        ok = false;
        continue;
      }
      double code = static_cast<double>(static_cast<int>(sc.selector) * 2 + (sc.world ? 1 : 0));
      x->args.push_back(Const(ir::Value::Float(code), key.span));
      ir::ExprPtr v = LowerExpr(*e.args[i + 1], ctx);
      if (!IsPoison(*v) && !NumericType(v->type)) {
        diags_.Emit(DiagKind::WrongArgType, v->span, (i + 1) / 2, "comp", "a number", ir::TypeName(v->type));
        ok = false;
      }
      x->args.push_back(std::move(v));
    }
    return ok ? std::move(x) : Poison(e.span);
  }

  // `30% : a 20% : b else : c`: percentages are numbers that sum to at most 100;
  // the value draws from the shape's random stream (an attr's or const's from
  // the start shape's, once: CGA evaluates both before any rule).
  ir::ExprPtr LowerChance(const ast::Expr& e, ExprCtx& ctx) {
    auto x = std::make_unique<ir::Expr>();
    x->op = ir::ExprOp::Chance;
    x->span = e.span;
    double sum = 0;
    bool all_const = true;
    Type type = Type::Error;
    for (size_t i = 0; i < e.args.size(); ++i) {
      x->args.push_back(LowerExpr(*e.args[i], ctx));
      const ir::Expr& a = *x->args.back();
      if (IsPoison(a)) return Poison(e.span);
      bool odds = i + 1 < e.args.size() && i % 2 == 0;
      if (odds) {
        if (!NumericType(a.type)) {
          diags_.Emit(DiagKind::TypeMismatch, a.span, fmt::format("a percentage must be a number, not {}", ir::TypeName(a.type)));
          return Poison(e.span);
        }
        if (IsConst(a)) {
          if (a.constant.num < 0) {
            diags_.Emit(DiagKind::ProbabilityNegative, a.span, a.constant.ToString());
            return Poison(e.span);
          }
          sum += a.constant.num;
        } else {
          all_const = false;
        }
      } else {
        type = type == Type::Error ? a.type : type == a.type ? type : Type::Any;
      }
    }
    if (all_const && sum > 100 + 1e-9) {
      diags_.Emit(DiagKind::ProbabilityOver100, e.span, ir::Value::Float(sum).ToString());
      return Poison(e.span);
    }
    x->type = type == Type::Error ? Type::Any : type;
    return x;
  }

  // Folds an array literal or index whose operands are constant; reports why
  // it cannot be formed (mixed item types, an index outside the array).
  ir::ExprPtr FoldArrayOp(ir::ExprPtr x) {
    if (!std::all_of(x->args.begin(), x->args.end(), [](auto& a) { return IsConst(*a); })) {
      return x;
    }
    std::vector<ir::Value> vals;
    for (auto& a : x->args) vals.push_back(a->constant);
    ir::EvalResult r = x->op == ir::ExprOp::MakeArray
                           ? ir::MakeArrayValue(vals.data(), vals.size(), x->index)
                           : ir::IndexValue(vals[0], vals.data() + 1, vals.size() - 1);
    if (!r.ok()) {
      diags_.Emit(DiagKind::BadArrayValue, x->span, r.error);
      return Poison(x->span);
    }
    return Const(r.value, x->span);
  }

  ir::ExprPtr LowerArray(const ast::Expr& e, ExprCtx& ctx) {
    for (size_t r = 1; r < e.row_sizes.size(); ++r) {
      if (e.row_sizes[r] != e.row_sizes[0]) {
        diags_.Emit(DiagKind::RaggedArray, e.span, r + 1, e.row_sizes[r], e.row_sizes[0]);
        return Poison(e.span);
      }
    }
    auto x = std::make_unique<ir::Expr>();
    x->op = ir::ExprOp::MakeArray;
    x->index = static_cast<uint32_t>(std::max<size_t>(e.row_sizes.size(), 1));
    x->span = e.span;
    Type element = Type::Any;
    for (const auto& a : e.args) {
      x->args.push_back(LowerExpr(*a, ctx));
      const ir::Expr& item = *x->args.back();
      if (IsPoison(item)) return Poison(e.span);
      Type t = ir::IsArray(item.type) ? ir::ElementOf(item.type) : item.type;
      if (t == Type::Any) continue;
      if (element == Type::Any) element = t;
      if (t != element) {
        diags_.Emit(DiagKind::TypeMismatch, item.span,
                    fmt::format("array items must all have one type: this one is {}, the items before it {}",
                                ir::TypeName(t), ir::TypeName(element)));
        return Poison(e.span);
      }
    }
    // `[]` is an empty float array; items of unknown type leave the type open.
    x->type = element != Type::Any ? ir::ArrayOf(element) : e.args.empty() ? Type::FloatArray : Type::Any;
    return FoldArrayOp(std::move(x));
  }

  ir::ExprPtr LowerIndex(const ast::Expr& e, ExprCtx& ctx) {
    auto x = std::make_unique<ir::Expr>();
    x->op = ir::ExprOp::Index;
    x->span = e.span;
    for (const auto& a : e.args) {
      x->args.push_back(LowerExpr(*a, ctx));
      if (IsPoison(*x->args.back())) return Poison(e.span);
    }
    Type base = x->args[0]->type;
    if (!ir::IsArray(base) && base != Type::Any) {
      diags_.Emit(DiagKind::TypeMismatch, x->args[0]->span,
                  fmt::format("only arrays can be indexed, not {}", ir::TypeName(base)));
      return Poison(e.span);
    }
    Type index = x->args[1]->type;
    bool picks = index == Type::FloatArray || index == Type::BoolArray;
    for (size_t i = 1; i < x->args.size(); ++i) {
      Type t = x->args[i]->type;
      bool ok = NumericType(t) || (x->args.size() == 2 && picks);
      if (!ok) {
        diags_.Emit(DiagKind::TypeMismatch, x->args[i]->span,
                    fmt::format("an array index must be a number{}, not {}",
                                x->args.size() == 2 ? ", an index array or a bool mask" : "", ir::TypeName(t)));
        return Poison(e.span);
      }
    }
    x->type = picks ? base : ir::ElementOf(base);
    return FoldArrayOp(std::move(x));
  }

  ir::ExprPtr LowerName(const ast::Expr& e, ExprCtx& ctx) {
    if (ctx.params != nullptr) {
      for (size_t i = 0; i < ctx.params->size(); ++i) {
        if ((*ctx.params)[i].name == e.text) {
          auto x = std::make_unique<ir::Expr>();
          x->op = ir::ExprOp::Param;
          x->type = Type::Any;
          x->index = static_cast<uint32_t>(i);
          x->span = e.span;
          return x;
        }
      }
    }
    int a = Lookup(attr_names_, e.text, *ctx.mod);
    if (a >= 0) {
      used_attrs_.insert(a);
      if (ctx.attr >= 0) {
        attr_deps_[ctx.attr].push_back(a);
      }
      const ir::Attr& attr = p_->attrs[a];
      if (attr.is_const && attr.init && IsConst(*attr.init)) {
        return Const(attr.init->constant, e.span);
      }
      auto x = std::make_unique<ir::Expr>();
      x->op = ir::ExprOp::Attr;
      x->type = attr_types_.count(a) ? attr_types_[a] : Type::Any;
      x->index = static_cast<uint32_t>(a);
      x->span = e.span;
      return x;
    }
    if (auto sa = ir::FindShapeAttr(e.text)) {
      return ShapeAttr(*sa, e.span);
    }
    if (e.text.find('.') != std::string::npos && (e.text.rfind("scope.", 0) == 0 || e.text.rfind("split.", 0) == 0 ||
                                                 e.text.rfind("comp.", 0) == 0)) {
      diags_.Emit(DiagKind::UnknownShapeAttr, e.span, e.text);
      return Poison(e.span);
    }
    // CGA calls a function without parameters by its bare name
    // (`texture(getRandomMap)`, `~rand`).
    auto builtin = ir::FindBuiltin(e.text);
    int f = LookupArity(function_names_, e.text, 0, *ctx.mod, false);
    if ((f >= 0 && p_->functions[f].params.empty()) || (builtin && ir::InfoOf(*builtin).min_args == 0)) {
      ast::Expr call;
      call.kind = ast::ExprKind::Call;
      call.span = e.span;
      call.name_span = e.span;
      call.text = e.text;
      return LowerCall(call, ctx);
    }
    if (MayComeFromFailedImport(e.text, *ctx.mod)) return Poison(e.span);
    std::vector<std::string> candidates = NamesOf(attr_names_);
    if (ctx.params != nullptr) {
      for (const ast::Param& p : *ctx.params) candidates.push_back(p.name);
    }
    diags_.Emit(DiagKind::UndefinedName, e.span, e.text, DidYouMean(e.text, candidates));
    return Poison(e.span);
  }

  // In an attr or const, a shape attribute reads the start shape (CGA
  // evaluates both once, before any rule is applied).
  ir::ExprPtr ShapeAttr(ir::ShapeAttrKind kind, Span span) {
    auto x = std::make_unique<ir::Expr>();
    x->op = ir::ExprOp::ShapeAttr;
    bool text = kind == ir::ShapeAttrKind::CompSel || kind == ir::ShapeAttrKind::InitialStartRule ||
                kind == ir::ShapeAttrKind::InitialName;
    x->type = text ? Type::String : Type::Float;
    x->index = static_cast<uint32_t>(kind);
    x->span = span;
    return x;
  }

  ir::ExprPtr LowerCall(const ast::Expr& e, ExprCtx& ctx) {
    std::vector<ir::ExprPtr> args;
    bool poisoned = false;
    int f = LookupArity(function_names_, e.text, e.args.size(), *ctx.mod, false);
    // A built-in's keyword argument (`assetInfo(a, sx)`, `inside(inter)`) is
    // its name as a string, unless a user function shadows the built-in.
    auto keyword_builtin = f < 0 ? ir::FindBuiltin(e.text) : std::nullopt;
    for (size_t i = 0; i < e.args.size(); ++i) {
      const ast::Expr& a = *e.args[i];
      bool keyword = keyword_builtin && ir::ArgKindAt(ir::InfoOf(*keyword_builtin).args, i) == 'k' &&
                     a.kind == ast::ExprKind::Name;
      args.push_back(keyword ? Const(ir::Value::String(a.text), a.span) : LowerExpr(a, ctx));
      poisoned |= IsPoison(*args.back());
    }
    int argc = static_cast<int>(args.size());
    if (f >= 0) {
      used_functions_.insert(f);
      const ir::Function& fn = p_->functions[f];
      if (argc != static_cast<int>(fn.params.size())) {
        diags_.Emit(DiagKind::WrongArity, e.span, e.text, ArityText(static_cast<int>(fn.params.size()),
                                                                    static_cast<int>(fn.params.size())),
                    argc);
        return Poison(e.span);
      }
      auto x = std::make_unique<ir::Expr>();
      x->op = ir::ExprOp::Function;
      x->type = Type::Any;
      x->index = static_cast<uint32_t>(f);
      x->args = std::move(args);
      x->span = e.span;
      return x;
    }
    if (auto b = ir::FindBuiltin(e.text)) {
      const ir::BuiltinInfo& info = ir::InfoOf(*b);
      if (argc < info.min_args || argc > info.max_args) {
        diags_.Emit(DiagKind::WrongArity, e.span, e.text, ArityText(info.min_args, info.max_args), argc);
        return Poison(e.span);
      }
      if (poisoned) {
        return Poison(e.span);
      }
      if (*b == ir::BuiltinKind::GeometryDu || *b == ir::BuiltinKind::GeometryDv) {
        diags_.Emit(DiagKind::Approximated, e.span, e.text, "the scope's extent in unitSpace and 1 in uvSpace",
                    "splitgram shapes have no texture coordinates");
      }
      if (*b >= ir::BuiltinKind::GeometryUMin && *b <= ir::BuiltinKind::GeometryVMax) {
        bool low = *b == ir::BuiltinKind::GeometryUMin || *b == ir::BuiltinKind::GeometryVMin;
        diags_.Emit(DiagKind::Approximated, e.span, e.text, low ? "0" : "1",
                    "splitgram shapes have no texture coordinates");
      }
      if (*b >= ir::BuiltinKind::Inside && *b <= ir::BuiltinKind::MinimumDistance) {
        diags_.Emit(DiagKind::Approximated, e.span, e.text,
                    *b == ir::BuiltinKind::MinimumDistance ? "1e9" : "false",
                    "splitgram has no occlusion queries: no other shape is ever near");
      }
      for (int i = 0; i < argc; ++i) {
        char k = ir::ArgKindAt(info.args, static_cast<size_t>(i));
        Type t = args[i]->type;
        bool single = *b == ir::BuiltinKind::ToFloat || *b == ir::BuiltinKind::ToBool || *b == ir::BuiltinKind::Len;
        const char* want = k == 'n' ? "a number" : k == 'a' ? "an array" : single ? "a single value" : nullptr;
        bool ok = k == 'n' ? NumericType(t) : k == 'a' ? (ir::IsArray(t) || t == Type::Any) : !(single && ir::IsArray(t));
        if (!ok) {
          diags_.Emit(DiagKind::WrongArgType, args[i]->span, i + 1, e.text, want, ir::TypeName(t));
          return Poison(e.span);
        }
      }
      bool all_const = ir::IsPure(*b) && std::all_of(args.begin(), args.end(), [](auto& a) { return IsConst(*a); });
      if (all_const) {
        std::vector<ir::Value> vals;
        for (auto& a : args) vals.push_back(a->constant);
        ir::EvalResult r = ir::ApplyBuiltin(*b, vals.data(), vals.size());
        if (r.ok()) {
          return Const(r.value, e.span);
        }
      }
      auto x = std::make_unique<ir::Expr>();
      x->op = ir::ExprOp::Builtin;
      // transpose keeps its argument's type.
      x->type = info.result == Type::Any && argc > 0 ? args[0]->type : info.result;
      x->index = static_cast<uint32_t>(*b);
      x->args = std::move(args);
      x->span = e.span;
      return x;
    }
    if (auto sa = ir::FindShapeAttr(e.text); sa && argc == 0) {
      return ShapeAttr(*sa, e.span);
    }
    if (MayComeFromFailedImport(e.text, *ctx.mod)) return Poison(e.span);
    std::vector<std::string> candidates = NamesOf(function_names_);
    for (int i = 0; i < ir::kBuiltinCount; ++i) {
      candidates.push_back(ir::InfoOf(static_cast<ir::BuiltinKind>(i)).name);
    }
    diags_.Emit(DiagKind::UndefinedFunction, e.name_span, e.text, DidYouMean(e.text, candidates));
    return Poison(e.span);
  }

  static ir::ExprOp IrOp(ast::Op op) {
    switch (op) {
      case ast::Op::Neg:
        return ir::ExprOp::Neg;
      case ast::Op::Not:
        return ir::ExprOp::Not;
      case ast::Op::Add:
        return ir::ExprOp::Add;
      case ast::Op::Sub:
        return ir::ExprOp::Sub;
      case ast::Op::Mul:
        return ir::ExprOp::Mul;
      case ast::Op::Div:
        return ir::ExprOp::Div;
      case ast::Op::Mod:
        return ir::ExprOp::Mod;
      case ast::Op::Lt:
        return ir::ExprOp::Lt;
      case ast::Op::Le:
        return ir::ExprOp::Le;
      case ast::Op::Gt:
        return ir::ExprOp::Gt;
      case ast::Op::Ge:
        return ir::ExprOp::Ge;
      case ast::Op::Eq:
        return ir::ExprOp::Eq;
      case ast::Op::Ne:
        return ir::ExprOp::Ne;
      case ast::Op::And:
        return ir::ExprOp::And;
      case ast::Op::Or:
        return ir::ExprOp::Or;
      default:
        return ir::ExprOp::Add;
    }
  }

  // The type of an operator with an array operand: `==` and `!=` compare whole
  // arrays, `&&` and `||` take none, the others apply item by item.
  Type ArrayOperatorType(const ast::Expr& e, ir::ExprOp op, const std::vector<ir::ExprPtr>& args) {
    auto item = [](Type t) { return ir::IsArray(t) ? ir::ElementOf(t) : t; };
    Type l = item(args[0]->type), r = args.size() > 1 ? item(args[1]->type) : Type::Float;
    auto fail = [&](const std::string& what) {
      diags_.Emit(DiagKind::TypeMismatch, e.span, what);
      return Type::Error;
    };
    if (op == ir::ExprOp::Eq || op == ir::ExprOp::Ne) return Type::Bool;
    if (op == ir::ExprOp::And || op == ir::ExprOp::Or) {
      return fail(fmt::format("operator `{}` needs bools, not arrays", ast::OpSpelling(e.op)));
    }
    Type result = ir::ItemType(op, l, r);
    if (result != Type::String && op != ir::ExprOp::Not && (!NumericType(l) || !NumericType(r))) {
      return fail(fmt::format("operator `{}` needs numbers, not {} items", ast::OpSpelling(e.op),
                              ir::TypeName(NumericType(l) ? r : l)));
    }
    return ir::ArrayOf(result);
  }

  ir::ExprPtr LowerOperator(const ast::Expr& e, ExprCtx& ctx) {
    std::vector<ir::ExprPtr> args;
    for (const auto& a : e.args) {
      args.push_back(LowerExpr(*a, ctx));
      if (IsPoison(*args.back())) {
        return Poison(e.span);
      }
    }
    if (e.kind == ast::ExprKind::Unary && e.op == ast::Op::Plus) {
      return std::move(args[0]);
    }
    ir::ExprOp op = e.kind == ast::ExprKind::Ternary ? ir::ExprOp::Select : IrOp(e.op);
    Type type = Type::Float;
    auto mismatch = [&](const std::string& what) {
      diags_.Emit(DiagKind::TypeMismatch, e.span, what);
      return Poison(e.span);
    };
    bool arrays = std::any_of(args.begin(), args.end(), [](auto& a) { return ir::IsArray(a->type); });
    if (arrays && op != ir::ExprOp::Select) {
      type = ArrayOperatorType(e, op, args);
      if (type == Type::Error) return Poison(e.span);
    } else switch (op) {
      case ir::ExprOp::Neg:
        if (!NumericType(args[0]->type)) return mismatch(fmt::format("operator `-` needs a number, not {}", ir::TypeName(args[0]->type)));
        break;
      case ir::ExprOp::Not:
        type = Type::Bool;
        break;
      case ir::ExprOp::Add:
        type = (args[0]->type == Type::String || args[1]->type == Type::String) ? Type::String
               : (args[0]->type == Type::Any || args[1]->type == Type::Any) ? Type::Any
                                                                             : Type::Float;
        break;
      case ir::ExprOp::Eq:
      case ir::ExprOp::Ne:
      case ir::ExprOp::And:
      case ir::ExprOp::Or:
        type = Type::Bool;
        break;
      case ir::ExprOp::Select: {
        if (args[0]->type == Type::String || ir::IsArray(args[0]->type)) {
          diags_.Emit(DiagKind::ConditionNotBool, args[0]->span, ir::TypeName(args[0]->type));
          return Poison(e.span);
        }
        Type a = args[1]->type, b = args[2]->type;
        type = a == b ? a : Type::Any;
        break;
      }
      default: {
        for (auto& a : args) {
          if (!NumericType(a->type)) {
            return mismatch(fmt::format("operator `{}` needs numbers, not {}", ast::OpSpelling(e.op), ir::TypeName(a->type)));
          }
        }
        bool cmp = op == ir::ExprOp::Lt || op == ir::ExprOp::Le || op == ir::ExprOp::Gt || op == ir::ExprOp::Ge;
        type = cmp ? Type::Bool : Type::Float;
      }
    }
    bool all_const = std::all_of(args.begin(), args.end(), [](auto& a) { return IsConst(*a); });
    if (all_const) {
      if (op == ir::ExprOp::Select) {
        return std::move(args[0]->constant.truthy() ? args[1] : args[2]);
      }
      std::vector<ir::Value> vals;
      for (auto& a : args) vals.push_back(a->constant);
      ir::EvalResult r = ir::ApplyOperator(op, vals.data(), vals.size());
      if (!r.ok()) {
        if (r.error == "division by zero") {
          diags_.Emit(DiagKind::DivisionByZero, e.span);
        } else {
          diags_.Emit(DiagKind::TypeMismatch, e.span, r.error);
        }
        return Poison(e.span);
      }
      return Const(r.value, e.span);
    }
    auto x = std::make_unique<ir::Expr>();
    x->op = op;
    x->type = type;
    x->args = std::move(args);
    x->span = e.span;
    return x;
  }

  // ---- Attributes and functions -------------------------------------------------

  void LowerAttrs() {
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
  static bool RoofExtrasSet(ir::OpKind op, const ir::Instr& in) {
    size_t i = op == ir::OpKind::RoofGable ? 3 : 2;
    if (i >= in.args.size() || in.args[i].value == nullptr) return false;
    const ir::Expr& v = *in.args[i].value;
    return v.op != ir::ExprOp::Const || v.constant.num != 0;
  }

  // CGA's import semantics: an attr of an imported file takes the value of the
  // importing file's attr of the same name, unless the import protects it
  // (`(name)`, or `()` for all) or sets it (`(name = expr)`, evaluated in the
  // importing file).
  void OverrideFromImporter(int attr, const ast::Decl& d, size_t module) {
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
  void CheckImportArgs() {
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

  void ApplyAnnotations(const ast::Decl& d, ir::Attr& a) {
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
            ((a.range_min && a.init->constant.num < *a.range_min) || (a.range_max && a.init->constant.num > *a.range_max))) {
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
  static bool IsEnumerationRange(const ast::Annotation& an) {
    size_t unnamed = 0;
    for (const ast::AnnotationArg& arg : an.args) {
      if (arg.value->kind == ast::ExprKind::String) return true;
      if (arg.key.empty()) ++unnamed;
    }
    return unnamed > 2;
  }

  void ReportAttrCycles() {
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

  void LowerFunctions() {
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

  // ---- Rules ------------------------------------------------------------------

  struct RuleCtx {
    const Module* mod = nullptr;
    const ast::Decl* decl = nullptr;
    int rule = -1;
    // True inside parts of split/comp/setback/repeat: calls there act on smaller shapes.
    bool reducing = false;
  };

  void LowerRules() {
    edges_.resize(p_->rules.size());
    for (size_t i = 0; i < rule_decls_.size(); ++i) {
      RuleCtx rc;
      rc.mod = &modules_[rule_decls_[i].second];
      rc.decl = rule_decls_[i].first;
      rc.rule = static_cast<int>(i);
      KnownSize known;
      if (options_.start_scope && rule_decls_[i].second == 0 && IsStartCandidate(*rc.decl)) {
        for (int k = 0; k < 3; ++k) known[k] = (*options_.start_scope)[k];
      }
      p_->rules[i].locals = LowerLocals(*rc.decl, *rc.mod);
      p_->rules[i].body = LowerBody(*rc.decl->body, rc, known);
    }
  }

  bool IsStartCandidate(const ast::Decl& d) const {
    if (!options_.start_rule.empty()) {
      return d.name == options_.start_rule;
    }
    return std::any_of(d.annotations.begin(), d.annotations.end(), [](auto& a) { return a.name == "StartRule"; });
  }

  ExprCtx ExprContextOf(const RuleCtx& rc) {
    ExprCtx ctx;
    ctx.mod = rc.mod;
    ctx.params = FrameNames(*rc.decl);
    return ctx;
  }

  ir::BodyPtr LowerBody(const ast::Body& b, RuleCtx& rc, KnownSize known) {
    auto body = std::make_unique<ir::Body>();
    switch (b.kind) {
      case ast::Body::Kind::Sequence:
        body->kind = ir::Body::Kind::Sequence;
        for (const ast::Element& el : b.elements) {
          LowerElement(el, *body, rc, known);
        }
        break;
      case ast::Body::Kind::Case:
        body->kind = ir::Body::Kind::Case;
        for (const ast::Branch& br : b.branches) {
          ExprCtx ctx = ExprContextOf(rc);
          ir::ExprPtr guard = LowerExpr(*br.guard, ctx);
          if (guard->type == Type::String || ir::IsArray(guard->type)) {
            diags_.Emit(DiagKind::ConditionNotBool, br.guard->span, ir::TypeName(guard->type));
          }
          body->branches.push_back({std::move(guard), LowerBody(*br.body, rc, known)});
        }
        break;
      case ast::Body::Kind::Stochastic: {
        body->kind = ir::Body::Kind::Stochastic;
        double sum = 0;
        bool all_const = true;
        for (const ast::Branch& br : b.branches) {
          ExprCtx ctx = ExprContextOf(rc);
          ir::ExprPtr guard = LowerExpr(*br.guard, ctx);
          if (!IsPoison(*guard) && !NumericType(guard->type)) {
            diags_.Emit(DiagKind::WrongArgType, br.guard->span, 1, "%", "a number", ir::TypeName(guard->type));
          }
          if (IsConst(*guard)) {
            if (guard->constant.num < 0) {
              diags_.Emit(DiagKind::ProbabilityNegative, br.guard->span, guard->constant.ToString());
            }
            sum += guard->constant.num;
          } else {
            all_const = false;
          }
          body->branches.push_back({std::move(guard), LowerBody(*br.body, rc, known)});
        }
        if (all_const && sum > 100.0 + 1e-9) {
          diags_.Emit(DiagKind::ProbabilityOver100, b.span, ir::Value::Float(sum).ToString());
        }
        break;
      }
    }
    if (b.otherwise) {
      body->otherwise = LowerBody(*b.otherwise, rc, known);
    }
    return body;
  }

  void LowerElement(const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known) {
    ir::Instr in;
    in.span = el.span;
    switch (el.kind) {
      case ast::ElementKind::Nil:
        in.kind = ir::InstrKind::Nil;
        body.has_successors = true;
        body.instrs.push_back(std::move(in));
        return;
      case ast::ElementKind::Push: {
        in.kind = ir::InstrKind::Push;
        body.instrs.push_back(std::move(in));
        KnownSize inner = known;
        for (const ast::Element& c : el.children) {
          LowerElement(c, body, rc, inner);
        }
        ir::Instr pop;
        pop.kind = ir::InstrKind::Pop;
        pop.span = el.span;
        body.instrs.push_back(std::move(pop));
        return;
      }
      case ast::ElementKind::Call:
        break;
    }
    bool qualified = el.name.find('.') != std::string::npos;
    if (!el.leaf && !qualified) {
      if (auto op = ir::FindOperation(el.name)) {
        if (!el.has_parens && ir::InfoOf(*op).min_args > 0) {
          // `comp` or `split` written without arguments is still an operation;
          // one that takes none may be written bare (`alignScopeToAxes`).
          diags_.Emit(DiagKind::WrongArity, el.span, el.name,
                      ArityText(ir::InfoOf(*op).min_args, ir::InfoOf(*op).max_args), 0);
          return;
        }
        LowerOperation(*op, el, body, rc, known);
        return;
      }
    }
    if (el.leaf) {
      if (!el.args.empty()) {
        diags_.Emit(DiagKind::LeafWithArgs, el.span, el.name);
      }
      AddLeaf(el, body, rc);
      return;
    }
    int rule = LookupArity(rule_names_, el.name, el.args.size(), *rc.mod, true);
    if (rule >= 0) {
      LowerRuleCall(el, rule, body, rc);
      return;
    }
    if (!qualified && NonGeometricCgaOperations().count(el.name)) {
      // Their arguments are not evaluated (a report may call what splitgram lacks).
      in.kind = ir::InstrKind::Ignored;
      body.instrs.push_back(std::move(in));
      return;
    }
    if (!qualified && ApproximatedCgaOperations().count(el.name)) {
      if (!el.has_block) {
        diags_.Emit(DiagKind::MissingBlock, el.name_span, el.name);
        return;
      }
      if (LowerApproximatedBlock(el, body, rc, known)) return;
    }
    if (!qualified && (IgnoredCgaOperations().count(el.name) || ApproximatedCgaOperations().count(el.name))) {
      diags_.Emit(DiagKind::UnsupportedOperation, el.name_span, el.name);
      // The block's rules are still checked (and count as used), though
      // nothing derives them.
      std::vector<ir::BodyPtr> unused;
      for (const ast::Part& p : el.parts) LowerPartBodies(p, rc, unused);
      in.kind = ir::InstrKind::Ignored;
      body.instrs.push_back(std::move(in));
      return;
    }
    if (qualified) {
      std::string alias = el.name.substr(0, el.name.rfind('.') + 1);
      auto known = [&](const std::set<std::string>& set) {
        return set.count(rc.mod->prefix + alias) > 0 || set.count(alias) > 0;
      };
      if (known(failed_imports_)) {
        // Already reported at the import.
        AddLeaf(el, body, rc);
        return;
      }
      if (!known(import_aliases_)) {
        diags_.Emit(DiagKind::UndefinedImport, el.name_span, alias.substr(0, alias.size() - 1));
        AddLeaf(el, body, rc);
        return;
      }
    }
    if (MayComeFromFailedImport(el.name, *rc.mod)) {
      AddLeaf(el, body, rc);
      return;
    }
    std::vector<std::string> candidates = NamesOf(rule_names_);
    if (el.has_parens || qualified) {
      Diagnostic& d = diags_.Emit(DiagKind::UndefinedRule, el.name_span, el.name);
      d.hint = DidYouMean(el.name, candidates).empty() ? std::string()
                                                       : DidYouMean(el.name, candidates).substr(2);
      AddLeaf(el, body, rc);
      return;
    }
    diags_.Emit(DiagKind::ImplicitLeaf, el.name_span, el.name, el.name, DidYouMean(el.name, candidates));
    AddLeaf(el, body, rc);
  }

  // True when a name is an attr, const or parameter visible in the rule.
  bool IsValueName(const std::string& name, const RuleCtx& rc) const {
    if (Lookup(attr_names_, name, *rc.mod) >= 0) return true;
    const std::vector<ast::Param>* params = rc.decl ? &rc.decl->params : nullptr;
    return params && std::any_of(params->begin(), params->end(), [&](const ast::Param& p) { return p.name == name; });
  }

  void LowerPartBodies(const ast::Part& p, RuleCtx& rc, std::vector<ir::BodyPtr>& out) {
    for (const ast::Part& q : p.group) LowerPartBodies(q, rc, out);
    if (p.body) {
      KnownSize none{};
      out.push_back(LowerBody(*p.body, rc, none));
    }
  }

  // CGA block operations splitgram approximates, with a warning: splitArea
  // splits by length (the same on a rectangle), and the others (innerRectangle,
  // shapeL/U/O, setbackPerEdge, setbackToArea, splitAndSetbackPerimeter,
  // inline) give the whole shape to their first part. False for the rest.
  bool LowerApproximatedBlock(const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known) {
    if (el.name == "splitArea") {
      diags_.Emit(DiagKind::Approximated, el.name_span, el.name, "a split by length",
                  "the same as by area on a rectangle");
      LowerOperation(ir::OpKind::Split, el, body, rc, known);
      return true;
    }
    if (el.parts.empty()) return false;
    const ast::Part* first = &el.parts[0];
    while (first->kind == ast::Part::Kind::Group && !first->group.empty()) first = &first->group[0];
    if (!first->body) return false;
    diags_.Emit(DiagKind::Approximated, el.name_span, el.name, "the whole shape to its first part",
                "splitgram does not compute this operation");
    ExprCtx ctx = ExprContextOf(rc);
    for (const ast::Arg& a : el.args) {
      if (a.value->kind != ast::ExprKind::Name || Lookup(attr_names_, a.value->text, *rc.mod) >= 0) {
        LowerExpr(*a.value, ctx);  // checked, for names and types
      }
    }
    // comp(f) { all = First }: the shape, unchanged, as one successor.
    ir::Instr in;
    in.kind = ir::InstrKind::Operation;
    in.op = ir::OpKind::Comp;
    in.span = el.span;
    ir::Arg f;
    f.keyword = 0;
    in.args.push_back(std::move(f));
    ir::SelectorCase all;
    all.selector = ir::Selector::All;
    all.merged = true;
    all.name = "all";
    all.span = first->span;
    bool saved = rc.reducing;
    rc.reducing = true;
    KnownSize none{};
    all.body = LowerBody(*first->body, rc, none);
    std::vector<ir::BodyPtr> unused;
    for (size_t i = 1; i < el.parts.size(); ++i) LowerPartBodies(el.parts[i], rc, unused);
    rc.reducing = saved;
    in.cases.push_back(std::move(all));
    body.has_successors = true;
    known = {};
    body.instrs.push_back(std::move(in));
    return true;
  }

  void AddLeaf(const ast::Element& el, ir::Body& body, RuleCtx& rc) {
    ir::Instr in;
    in.kind = ir::InstrKind::Leaf;
    in.span = el.span;
    in.target = AddSymbol(el.name, p_->rules[rc.rule].name, el.name_span);
    body.has_successors = true;
    body.instrs.push_back(std::move(in));
  }

  void LowerRuleCall(const ast::Element& el, int rule, ir::Body& body, RuleCtx& rc) {
    ir::Instr in;
    in.kind = ir::InstrKind::Call;
    in.span = el.span;
    in.target = static_cast<uint32_t>(rule);
    const ir::Rule& target = p_->rules[rule];
    ExprCtx ctx = ExprContextOf(rc);
    for (const ast::Arg& a : el.args) {
      if (a.relative) {
        diags_.Emit(DiagKind::RelativeNotAllowed, a.span);
      }
      in.call_args.push_back(LowerExpr(*a.value, ctx));
    }
    if (in.call_args.size() != target.params.size()) {
      int n = static_cast<int>(target.params.size());
      Diagnostic& d = diags_.Emit(DiagKind::WrongArity, el.span, el.name, ArityText(n, n),
                                  static_cast<int>(in.call_args.size()));
      d.labels.push_back({target.span, fmt::format("`{}` is defined here", target.name)});
      in.call_args.resize(target.params.size());
      for (auto& a : in.call_args) {
        if (!a) a = Const(ir::Value::Float(0), el.span);
      }
    }
    edges_[rc.rule].push_back({rule, rc.reducing, el.span});
    body.has_successors = true;
    body.instrs.push_back(std::move(in));
  }

  // ---- Operations ---------------------------------------------------------------

  // Operations whose keyword arguments each have their own place: the range
  // of KeywordsOf(op) indices each position takes, and how to say so.
  struct KeywordPlace {
    size_t arg;
    int lo, hi;
    const char* want;
  };
  static std::vector<KeywordPlace> KeywordPlacesOf(ir::OpKind op) {
    switch (op) {
      case ir::OpKind::TranslateCga:
      case ir::OpKind::RotateCga:
        return {{0, 0, 1, "`rel` or `abs`"}, {1, 2, 5, "`scope`, `world`, `object` or `pivot`"}};
      case ir::OpKind::Scatter:
        return {{0, 0, 2, "`surface`, `volume` or `scope`"},
                {2, 3, 4, "`uniform` or `gaussian`"},
                {3, 5, 11, "`center`, `front`, `back`, `left`, `right`, `top` or `bottom`"}};
      case ir::OpKind::Insert:
        return {{1, 0, 1, "`yUp` or `zUp`"},
                {2, 2, 4, "`alignSizeAndPosition`, `keepSizeAndPosition` or `keepSizeAlignPosition`"},
                {3, 5, 6, "`numericalCleanup` or `noCleanup`"}};
      default:
        return {};
    }
  }

  // The texturing operations model uv set 0 (the colour map) only: a
  // constant other set, and setupProjection's uwFactor, are reported (W0311).
  void WarnUvSet(ir::OpKind op, const ast::Element& el, const ir::Instr& in) {
    if (!ir::TakesUvSet(op)) return;
    const ir::Expr* set = in.args.empty() ? nullptr : in.args[0].value.get();
    if (set != nullptr && IsConst(*set) && set->constant.type == Type::Float && set->constant.num != 0) {
      diags_.Emit(DiagKind::Approximated, el.args[0].span, ir::InfoOf(op).name, "nothing for this uv set",
                  "only uv set 0, the colour map, is modelled");
    }
    if (op == ir::OpKind::SetupProjection && el.args.size() > 6) {
      diags_.Emit(DiagKind::Approximated, el.args[6].span, "setupProjection", "a projection without uwFactor",
                  "the w axis does not shift u");
    }
  }

  // Reports every keyword argument out of its place (E0303); true when none is.
  bool CheckKeywordPlaces(ir::OpKind op, const ast::Element& el, const ir::Instr& in) {
    bool ok = true;
    for (const KeywordPlace& place : KeywordPlacesOf(op)) {
      if (place.arg >= in.args.size()) continue;
      int k = in.args[place.arg].keyword;
      if (k < place.lo || k > place.hi) {
        diags_.Emit(DiagKind::BadAxis, el.args[place.arg].span, KeywordsOf(op)[k], ir::InfoOf(op).name, place.want);
        ok = false;
      }
    }
    return ok;
  }

  std::vector<std::string> KeywordsOf(ir::OpKind op) const {
    switch (op) {
      case ir::OpKind::Comp:
        return {"f", "e", "v"};
      case ir::OpKind::Split:
        // unitSpace and uvSpace come with split(u|v, ...), taken as x and y.
        return {"adjust", "noAdjust", "unitSpace", "uvSpace"};
      case ir::OpKind::Center:
        return {"x", "y", "z", "xy", "xz", "yz", "xyz"};
      case ir::OpKind::Offset:
        return {"all", "inside", "border"};
      case ir::OpKind::AlignScopeToAxes:
        return {"x", "y", "z"};
      case ir::OpKind::Rotate:
        return {"scopeOrigin", "scopeCenter"};
      case ir::OpKind::TranslateCga:
      case ir::OpKind::RotateCga:
        // The runtime reads the indices: 0 rel, 1 abs, 2.. the coordinate systems (3 world).
        return {"rel", "abs", "scope", "world", "object", "pivot"};
      case ir::OpKind::AlignScopeToGeometry:
        return {"yUp", "zUp"};
      case ir::OpKind::SetupProjection:
        // The runtime reads the indices: 0-5 scope axes, 6-11 world axes, in this order.
        return {"scope.xy", "scope.xz", "scope.yx", "scope.yz", "scope.zx", "scope.zy",
                "world.xy", "world.xz", "world.yx", "world.yz", "world.zx", "world.zy"};
      case ir::OpKind::Scatter:
        // The runtime reads the indices: 0-2 domains, 3-4 distributions, 5.. the gaussian's centre.
        return {"surface", "volume", "scope", "uniform", "gaussian", "center", "front", "back", "left", "right",
                "top", "bottom"};
      case ir::OpKind::Insert:
        // The runtime reads the indices: 0 yUp, 1 zUp, 2.. the insert modes, 5.. the clean-up modes.
        return {"yUp",          "zUp",      "alignSizeAndPosition", "keepSizeAndPosition", "keepSizeAlignPosition",
                "numericalCleanup", "noCleanup"};
      case ir::OpKind::Extrude:
        // Index order matters to the runtime: even = along the face, odd = world up; >= 4 flat top.
        return {"face.normal", "world.y", "vertex.normal", "world.up",
                "face.normal.flatTop", "world.y.flatTop", "vertex.normal.flatTop", "world.up.flatTop"};
      default:
        return {};
    }
  }

  void LowerOperation(ir::OpKind op, const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known) {
    const ir::OpInfo& info = ir::InfoOf(op);
    ir::Instr in;
    in.kind = ir::InstrKind::Operation;
    in.op = op;
    in.span = el.span;
    int argc = static_cast<int>(el.args.size());
    if (argc < info.min_args || argc > info.max_args) {
      diags_.Emit(DiagKind::WrongArity, el.span, info.name, ArityText(info.min_args, info.max_args), argc);
      return;
    }
    bool ok = true;
    ExprCtx ctx = ExprContextOf(rc);
    if (op == ir::OpKind::Set) {
      LowerSet(el, in, body, rc, known, ctx);
      return;
    }
    // alignScopeToGeometry(up, largest|any|index, longest|any|index): the
    // keywords become -1 (largest, longest) or 0 (any).
    std::deque<ast::Arg> replaced;
    std::vector<const ast::Arg*> args_of;
    for (size_t i = 0; i < el.args.size(); ++i) {
      const ast::Expr& v = *el.args[i].value;
      bool word = op == ir::OpKind::AlignScopeToGeometry && i > 0 && v.kind == ast::ExprKind::Name &&
                  (v.text == "largest" || v.text == "longest" || v.text == "any" || v.text == "auto" ||
                   v.text.rfind("world.", 0) == 0);
      // split(u|v, unitSpace|uvSpace, uvSet): splitgram has no texture
      // coordinates; u splits along the scope's x, v along its y.
      bool uv = op == ir::OpKind::Split && i == 0 && v.kind == ast::ExprKind::Name && (v.text == "u" || v.text == "v");
      if (!word && !uv) {
        args_of.push_back(&el.args[i]);
        continue;
      }
      if (v.text.rfind("world.", 0) == 0 || v.text == "auto") {
        diags_.Emit(DiagKind::Approximated, v.span, v.text, "the largest face or the longest edge",
                    "world-relative and automatic choices are not computed");
      }
      if (uv) {
        diags_.Emit(DiagKind::Approximated, v.span, fmt::format("split({})", v.text),
                    v.text == "u" ? "a split along the scope's x" : "a split along the scope's y",
                    "splitgram shapes have no texture coordinates");
      }
      ast::Arg& a = replaced.emplace_back();
      a.span = el.args[i].span;
      a.value = std::make_unique<ast::Expr>();
      a.value->span = v.span;
      if (uv) {
        a.value->kind = ast::ExprKind::Name;
        a.value->text = v.text == "u" ? "x" : "y";
      } else {
        a.value->kind = ast::ExprKind::Number;
        a.value->number = v.text == "any" ? 0 : -1;
      }
      args_of.push_back(&a);
    }
    // CGA's r(scopeCenter, x, y, z): a leading pivot keyword.
    // CGA's extrude(world.y, h): a leading direction keyword.
    const char* kinds = op == ir::OpKind::Rotate && argc == 4    ? "knnn"
                        : op == ir::OpKind::Extrude && argc == 2 ? "kn"
                                                                 : info.arg_kinds;
    for (int i = 0; i < argc; ++i) {
      char kind = ir::ArgKindAt(kinds, static_cast<size_t>(i));
      ok &= LowerArg(op, kind, i, *args_of[static_cast<size_t>(i)], in, ctx);
    }
    if (ok && (op == ir::OpKind::RoofGable || op == ir::OpKind::RoofHip) && RoofExtrasSet(op, in)) {
      diags_.Emit(DiagKind::Approximated, el.name_span, info.name, "a roof whose ridges follow the skeleton",
                  "`even` is not applied");
    }
    if (ok) WarnUvSet(op, el, in);
    if (ok) ok = CheckKeywordPlaces(op, el, in);
    if (!ok) {
      return;
    }
    bool wants_block = info.block != ir::BlockKind::None;
    if (wants_block && !el.has_block) {
      diags_.Emit(DiagKind::MissingBlock, el.name_span, info.name);
      return;
    }
    if (!wants_block && el.has_block) {
      diags_.Emit(DiagKind::UnexpectedBlock, el.name_span, info.name);
      return;
    }
    switch (info.block) {
      case ir::BlockKind::Split:
        in.axis = static_cast<ir::Axis>(in.args[0].keyword);
        in.repeat_all = el.repeat;
        in.parts = LowerSplitParts(el.parts, in.axis, rc, known, el.repeat);
        CheckSplitFit(in, known, el);
        body.has_successors = true;
        break;
      case ir::BlockKind::Repeat:
        in.axis = static_cast<ir::Axis>(in.args[0].keyword);
        if (el.parts.size() != 1 || el.parts[0].kind != ast::Part::Kind::Sized ||
            el.parts[0].size_kind == ast::SizeKind::Floating) {
          diags_.Emit(DiagKind::SyntaxError, el.span, "`repeat` takes one part: `{ size : body }` (an absolute or ' relative size)");
          return;
        }
        in.parts = LowerSplitParts(el.parts, in.axis, rc, known, false);
        body.has_successors = true;
        break;
      case ir::BlockKind::Comp:
      case ir::BlockKind::Setback:
        in.cases = LowerSelectorCases(op, el.parts, rc, known,
                                      op == ir::OpKind::Comp && in.args[0].keyword == 1);
        if (op == ir::OpKind::Comp && in.args[0].keyword != 0) {
          // Edges and vertices have no faces to merge into one shape.
          for (const ir::SelectorCase& c : in.cases) {
            if (c.merged) {
              diags_.Emit(DiagKind::SyntaxError, c.span, fmt::format("`selector = body` merges faces; comp({}) makes one shape per {}; write `selector : body`",
                                                                     in.args[0].keyword == 1 ? "e" : "v",
                                                                     in.args[0].keyword == 1 ? "edge" : "vertex"));
            }
          }
        }
        body.has_successors = true;
        break;
      case ir::BlockKind::Bare: {
        if (el.parts.size() != 1 || el.parts[0].key || el.parts[0].kind != ast::Part::Kind::Sized) {
          diags_.Emit(DiagKind::SyntaxError, el.span, fmt::format("`{}` takes one body: `{{ Tree }}`", info.name));
          return;
        }
        ir::SelectorCase only;
        only.span = el.parts[0].span;
        KnownSize child{};
        bool saved = rc.reducing;
        rc.reducing = true;
        only.body = LowerBody(*el.parts[0].body, rc, child);
        rc.reducing = saved;
        in.cases.push_back(std::move(only));
        body.has_successors = true;
        break;
      }
      case ir::BlockKind::None:
        break;
    }
    UpdateKnownSize(in, known);
    body.instrs.push_back(std::move(in));
  }

  // set(attr, value); set(material.color, c) and set(material.name, s) are
  // color(c) and material(s); the other CGA shape attributes are ignored with a warning.
  void LowerSet(const ast::Element& el, ir::Instr& in, ir::Body& body, RuleCtx& rc, KnownSize& known,
                ExprCtx& ctx) {
    const ast::Expr& target = *el.args[0].value;
    if (target.kind != ast::ExprKind::Name) {
      diags_.Emit(DiagKind::BadSetTarget, el.args[0].span, "the first argument of `set` must name an attr");
      return;
    }
    const std::string& name = target.text;
    if (name == "material.color" || name == "material.name") {
      ir::OpKind as = name == "material.color" ? ir::OpKind::Color : ir::OpKind::Material;
      if (LowerArg(as, name == "material.color" ? 'c' : 's', 0, el.args[1], in, ctx)) {
        in.op = as;
        UpdateKnownSize(in, known);
        body.instrs.push_back(std::move(in));
      }
      return;
    }
    if (name == "scope.sx" || name == "scope.sy" || name == "scope.sz") {
      // set(scope.sy, h) is s('1, h, '1).
      in.op = ir::OpKind::Scale;
      for (int k = 0; k < 3; ++k) {
        ir::Arg arg;
        if (k == name.back() - 'x') {
          arg.value = LowerExpr(*el.args[1].value, ctx);
          arg.relative = el.args[1].relative;
        } else {
          arg.value = Const(ir::Value::Float(1), el.span);
          arg.relative = true;
        }
        in.args.push_back(std::move(arg));
      }
      UpdateKnownSize(in, known);
      body.instrs.push_back(std::move(in));
      return;
    }
    int a = Lookup(attr_names_, name, *rc.mod);
    if (a < 0) {
      static const char* const kShapeAttrPrefixes[] = {"material.", "trim.", "comp.", "seedian", "initialShape.",
                                                       "scope.", "pivot."};
      for (const char* prefix : kShapeAttrPrefixes) {
        if (name.rfind(prefix, 0) == 0) {
          diags_.Emit(DiagKind::UnsupportedOperation, el.name_span, fmt::format("set({})", name));
          in.kind = ir::InstrKind::Ignored;
          body.instrs.push_back(std::move(in));
          return;
        }
      }
      if (!MayComeFromFailedImport(name, *rc.mod)) {
        diags_.Emit(DiagKind::UndefinedName, target.span, name, DidYouMean(name, NamesOf(attr_names_)));
      }
      return;
    }
    const ir::Attr& attr = p_->attrs[a];
    if (attr.is_const) {
      diags_.Emit(DiagKind::BadSetTarget, target.span, fmt::format("`{}` is a const; only attrs can be set", name));
      return;
    }
    used_attrs_.insert(a);
    ir::Arg key;
    key.keyword = a;
    in.args.push_back(std::move(key));
    if (el.args[1].relative) {
      diags_.Emit(DiagKind::RelativeNotAllowed, el.args[1].span);
      return;
    }
    ir::Arg value;
    value.value = LowerExpr(*el.args[1].value, ctx);
    if (IsPoison(*value.value)) return;
    Type want = attr_types_.count(a) ? attr_types_[a] : Type::Any;
    Type got = value.value->type;
    bool numeric = NumericType(want) && NumericType(got) && want != Type::Bool && got != Type::Bool;
    if (want != Type::Any && got != Type::Any && want != got && !numeric) {
      diags_.Emit(DiagKind::WrongArgType, el.args[1].span, 2, "set", fmt::format("a {} like `{}`", ir::TypeName(want), name),
                  ir::TypeName(got));
      return;
    }
    in.args.push_back(std::move(value));
    body.instrs.push_back(std::move(in));
  }

  bool LowerArg(ir::OpKind op, char kind, int i, const ast::Arg& a, ir::Instr& in, ExprCtx& ctx) {
    const ir::OpInfo& info = ir::InfoOf(op);
    ir::Arg arg;
    arg.relative = a.relative;
    arg.floating = a.floating && kind == 'r';
    if (a.relative && kind != 'r') {
      diags_.Emit(DiagKind::RelativeNotAllowed, a.span);
      return false;
    }
    if (kind == 'a' || kind == 'k') {
      std::vector<std::string> words = kind == 'a' ? std::vector<std::string>{"x", "y", "z"} : KeywordsOf(op);
      std::string word = a.value->kind == ast::ExprKind::Name ? a.value->text : std::string();
      auto it = std::find(words.begin(), words.end(), word);
      if (it == words.end()) {
        diags_.Emit(DiagKind::BadAxis, a.span, word.empty() ? "this" : word, info.name,
                    fmt::format("one of `{}`", fmt::join(words, "`, `")));
        return false;
      }
      arg.keyword = static_cast<int>(it - words.begin());
      in.args.push_back(std::move(arg));
      return true;
    }
    arg.value = LowerExpr(*a.value, ctx);
    if (IsPoison(*arg.value)) {
      return false;
    }
    Type t = arg.value->type;
    if (kind == 'c' && i == 0 && t == Type::String) {
      float rgb[3];
      if (IsConst(*arg.value) && !ir::ParseColor(arg.value->constant.text(), rgb)) {
        diags_.Emit(DiagKind::BadColor, a.span, arg.value->constant.text());
        return false;
      }
    } else if (kind == 'v') {
      // Any value (print).
    } else if (kind == 'b') {
      if (t != Type::Bool && t != Type::Any) {
        diags_.Emit(DiagKind::WrongArgType, a.span, i + 1, info.name, "a bool", ir::TypeName(t));
        return false;
      }
    } else if (kind == 's') {
      if (t != Type::String && t != Type::Any) {
        diags_.Emit(DiagKind::WrongArgType, a.span, i + 1, info.name, "a string", ir::TypeName(t));
        return false;
      }
    } else if (!NumericType(t) && !(op == ir::OpKind::Setback && t == Type::FloatArray)) {
      // setback also takes one distance per edge (`setback(comp(fe) { ... })`).
      diags_.Emit(DiagKind::WrongArgType, a.span, i + 1, info.name, "a number", ir::TypeName(t));
      return false;
    }
    in.args.push_back(std::move(arg));
    return true;
  }

  std::vector<ir::SplitPart> LowerSplitParts(const std::vector<ast::Part>& parts, ir::Axis axis, RuleCtx& rc,
                                             const KnownSize& known, bool in_repeat) {
    std::vector<ir::SplitPart> out;
    bool saved = rc.reducing;
    rc.reducing = true;
    for (const ast::Part& p : parts) {
      ir::SplitPart sp;
      sp.span = p.span;
      if (p.kind == ast::Part::Kind::Group) {
        sp.group = true;
        sp.parts = LowerSplitParts(p.group, axis, rc, known, true);
        out.push_back(std::move(sp));
        continue;
      }
      sp.kind = static_cast<ir::SizeKind>(p.size_kind);
      if (!p.key) {
        diags_.Emit(DiagKind::SyntaxError, p.span, "a split part needs a size: `size : body`");
        continue;
      }
      if (p.merged) {
        diags_.Emit(DiagKind::SyntaxError, p.span, "`size = body` is for comp selectors; a split part is `size : body`");
      }
      ExprCtx ctx = ExprContextOf(rc);
      sp.size = LowerExpr(*p.key, ctx);
      if (!IsPoison(*sp.size) && !NumericType(sp.size->type)) {
        diags_.Emit(DiagKind::WrongArgType, p.key->span, 1, "split size", "a number", ir::TypeName(sp.size->type));
        sp.size = Poison(p.key->span);
      }
      KnownSize child = known;
      int k = static_cast<int>(axis);
      child[k].reset();
      if (IsConst(*sp.size)) {
        if (sp.kind == ir::SizeKind::Absolute && !in_repeat) {
          child[k] = sp.size->constant.num;
        } else if (sp.kind == ir::SizeKind::Relative && known[k]) {
          child[k] = sp.size->constant.num * *known[k];
        }
      }
      sp.body = LowerBody(*p.body, rc, child);
      out.push_back(std::move(sp));
    }
    rc.reducing = saved;
    return out;
  }

  void CheckSplitFit(const ir::Instr& in, const KnownSize& known, const ast::Element& el) {
    int k = static_cast<int>(in.axis);
    if (!known[k] || in.repeat_all) {
      return;
    }
    double sum = 0;
    for (const ir::SplitPart& p : in.parts) {
      if (p.group || p.kind == ir::SizeKind::Floating || !IsConst(*p.size)) {
        return;
      }
      sum += p.kind == ir::SizeKind::Relative ? p.size->constant.num * *known[k] : p.size->constant.num;
    }
    if (sum > *known[k] * (1 + 1e-9) + 1e-9) {
      static const char* kAxes[] = {"x", "y", "z"};
      diags_.Emit(DiagKind::SplitDoesNotFit, el.span, ir::Value::Float(sum).ToString(),
                  ir::Value::Float(*known[k]).ToString(), kAxes[k]);
    }
  }

  void UpdateKnownSize(const ir::Instr& in, KnownSize& known) {
    if (in.op == ir::OpKind::Scale) {
      for (int k = 0; k < 3; ++k) {
        const ir::Arg& a = in.args[k];
        if (!IsConst(*a.value)) {
          known[k].reset();
        } else if (a.relative) {
          known[k] = known[k] ? std::optional<double>(*known[k] * a.value->constant.num) : std::nullopt;
        } else {
          known[k] = a.value->constant.num;
        }
      }
    } else if (in.op != ir::OpKind::Translate && in.op != ir::OpKind::Color && in.op != ir::OpKind::Material &&
               in.op != ir::OpKind::Print && in.op != ir::OpKind::Center && in.op != ir::OpKind::Insert &&
               !((in.op == ir::OpKind::PrimitiveCube || in.op == ir::OpKind::PrimitiveQuad) && in.args.empty()) &&
               in.op != ir::OpKind::Split && in.op != ir::OpKind::Comp && in.op != ir::OpKind::Setback &&
               in.op != ir::OpKind::Repeat) {
      known = {};
    }
  }

  // The selector a word names for comp or setback (`front`, `world.up`,
  // `street.side`); false when it names none.
  static bool SelectorOfWord(const std::string& written, ir::OpKind op, bool edges, ir::SelectorCase& sc) {
    using S = ir::Selector;
    static const std::vector<std::pair<std::string, S>> kComp = {
        {"front", S::Front}, {"back", S::Back},         {"left", S::Left},         {"right", S::Right},
        {"top", S::Top},     {"bottom", S::Bottom},     {"side", S::Side},         {"vertical", S::Vertical},
        {"horizontal", S::Horizontal}, {"inside", S::Inside}, {"border", S::Border}, {"all", S::All},
        {"aslant", S::Aslant}, {"nutant", S::Nutant}, {"eave", S::Eave}, {"ridge", S::Ridge},
        {"hip", S::Hip}, {"valley", S::Valley}};
    // CGA's world directions (x east, y up, z south).
    static const std::vector<std::pair<std::string, S>> kWorld = {
        {"up", S::Top},     {"down", S::Bottom}, {"north", S::Back}, {"south", S::Front},
        {"east", S::Right}, {"west", S::Left}};
    static const std::vector<std::pair<std::string, S>> kSetback = {
        {"front", S::Front}, {"back", S::Back}, {"left", S::Left},  {"right", S::Right},
        {"side", S::Side},   {"all", S::All},   {"remainder", S::Remainder}};
    const auto& table = op == ir::OpKind::Comp ? kComp : kSetback;
    std::string word = written;
    if (word.rfind("world.", 0) == 0) {
      sc.world = true;
      word = word.substr(6);
      auto w = std::find_if(kWorld.begin(), kWorld.end(), [&](auto& e) { return e.first == word; });
      if (w != kWorld.end()) word = NameOf(w->second);
    } else if (word.rfind("object.", 0) == 0 || word.rfind("street.", 0) == 0) {
      // Relative to the initial shape (object) or its street edge: taken
      // relative to the current scope (docs/cga-coverage.md).
      word = word.substr(7);
    }
    auto it = std::find_if(table.begin(), table.end(), [&](auto& e) { return e.first == word; });
    if (it == table.end()) return false;
    if (sc.world && (it->second == S::Inside || it->second == S::Border || it->second == S::All)) return false;
    bool edge_only = it->second == S::Eave || it->second == S::Ridge || it->second == S::Hip || it->second == S::Valley;
    if (edge_only && !edges) return false;
    sc.selector = it->second;
    return true;
  }

  void ReportBadSelector(ir::OpKind op, const ast::Expr* key, Span span) {
    static const char* const kComp = "`front`, `back`, `left`, `right`, `top`, `bottom`, `side`, `vertical`, "
                                     "`horizontal`, `inside`, `border`, `all`, `aslant`, `nutant`, `eave`, `ridge`, "
                                     "`hip`, `valley` (eave, ridge, hip and valley in comp(e) only), a face index, or "
                                     "`world.`, `object.` or `street.` before a direction";
    static const char* const kSetback = "`front`, `back`, `left`, `right`, `side`, `all`, `remainder`, or "
                                        "`world.`, `object.` or `street.` before a direction";
    diags_.Emit(DiagKind::BadSelector, key ? key->span : span,
                key && key->kind == ast::ExprKind::Name ? key->text : "this", ir::InfoOf(op).name,
                fmt::format("one of {}", op == ir::OpKind::Comp ? kComp : kSetback));
  }

  std::vector<ir::SelectorCase> LowerSelectorCases(ir::OpKind op, const std::vector<ast::Part>& parts, RuleCtx& rc,
                                                   const KnownSize& known, bool edges) {
    using S = ir::Selector;
    std::vector<ir::SelectorCase> out;
    bool saved = rc.reducing;
    rc.reducing = true;
    for (const ast::Part& p : parts) {
      ir::SelectorCase sc;
      sc.span = p.span;
      sc.merged = p.merged;
      bool ok = p.kind == ast::Part::Kind::Sized && p.size_kind == ast::SizeKind::Absolute && p.key;
      bool named = ok && p.key->kind == ast::ExprKind::Name;
      if (named && SelectorOfWord(p.key->text, op, edges, sc)) {
        sc.name = p.key->text;
      } else if (ok && op == ir::OpKind::Comp && p.key->kind == ast::ExprKind::Number) {
        sc.selector = S::Index;
        sc.index = static_cast<int>(p.key->number);
        sc.name = fmt::format("{}", sc.index);
      } else if (ok && op == ir::OpKind::Comp && (!named || IsValueName(p.key->text, rc))) {
        // A face index computed per shape (`inxe1 + 1 = Glass`, a const).
        ExprCtx ctx = ExprContextOf(rc);
        sc.index_expr = LowerExpr(*p.key, ctx);
        sc.selector = S::Index;
        sc.name = "index";
        if (!IsPoison(*sc.index_expr) && !NumericType(sc.index_expr->type)) {
          diags_.Emit(DiagKind::WrongArgType, p.key->span, 1, "face index", "a number",
                      ir::TypeName(sc.index_expr->type));
        }
      } else {
        ok = false;
      }
      if (!ok) {
        ReportBadSelector(op, p.key.get(), p.span);
        continue;
      }
      KnownSize child{};
      (void)known;
      sc.body = p.body ? LowerBody(*p.body, rc, child) : std::make_unique<ir::Body>();
      out.push_back(std::move(sc));
    }
    rc.reducing = saved;
    return out;
  }

  // ---- Start rule and rule graph ---------------------------------------------------

  void ChooseStartRule() {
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
  void ReadStartAnnotations(const ast::Decl& d) {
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
  void ReadStartLot(const ast::Annotation& an) {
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

  void AnalyseRuleGraph() {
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
  void ReportNonReducingCycles() {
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

  void ReportUnusedValues() {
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

  struct Edge {
    int to;
    bool reducing;
    Span span;
  };

 public:
  // Attr indices in dependency order (each after the attrs it reads).
  std::vector<int> attr_order_;

 private:
  Compilation& c_;
  DiagnosticEngine& diags_;
  const CheckOptions& options_;
  ir::Program* p_ = nullptr;
  std::vector<Module> modules_;
  // Module prefixes ("lib.") of imports that loaded, and of those that failed.
  std::set<std::string> import_aliases_, failed_imports_;
  std::set<int> failed_merges_;
  Project project_;
  std::unordered_map<std::string, DeclRef> attr_names_, function_names_, rule_names_;
  // Parameters followed by local variables, for declarations that have locals.
  std::map<const ast::Decl*, std::vector<ast::Param>> frame_names_;
  std::vector<std::pair<const ast::Decl*, size_t>> attr_decls_, function_decls_, rule_decls_;
  std::unordered_map<int, Type> attr_types_;
  std::vector<std::vector<int>> attr_deps_;
  bool cycle_reported_ = false;
  std::set<int> used_attrs_, used_functions_;
  std::vector<std::vector<Edge>> edges_;
};

Compilation CompileLoaded(Compilation c, DiagnosticEngine& diags, const CheckOptions& options) {
  c.files.push_back(Parse(c.sources, 0, diags, options.parse_limits));
  Checker checker(c, diags, options);
  checker.Run();
  c.program->attr_order = checker.attr_order_;
  diags.DropCascades(c.sources);
  diags.Sort();
  return c;
}

}  // namespace


bool ReadFile(const std::string& path, std::string& out, std::string& error, uint64_t max_bytes) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    error = "it is a directory";
    return false;
  }
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec)) {
    // A FIFO or device would block or never end.
    error = "it is not a regular file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = fs::exists(path, ec) ? "permission denied" : "no such file";
    return false;
  }
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  if (size < 0) {
    error = "cannot read it";
    return false;
  }
  if (static_cast<uint64_t>(size) > max_bytes) {
    error = fmt::format("it is {} bytes, more than the limit of {} bytes (raise it with `--max-file-bytes`)", size,
                        max_bytes);
    return false;
  }
  in.seekg(0);
  out.resize(static_cast<size_t>(size));
  in.read(out.data(), size);
  if (!in) {
    error = "read failed";
    return false;
  }
  return true;
}

Compilation CompileFile(const std::string& path, DiagnosticEngine& diags, const CheckOptions& options) {
  std::string text, error;
  if (!ReadFile(path, text, error, options.max_file_bytes)) {
    Compilation c;
    diags.Emit(DiagKind::ImportFailed, Span{}, path, error);
    return c;
  }
  return CompileText(path, std::move(text), diags, options);
}

Compilation CompileText(const std::string& path, std::string text, DiagnosticEngine& diags,
                        const CheckOptions& options) {
  Compilation c;
  DecodedSource decoded = DecodeSourceText(text);
  uint32_t id = c.sources.Add(path, std::move(text));
  ReportEncoding(id, decoded, diags);
  return CompileLoaded(std::move(c), diags, options);
}

void ReportEncoding(uint32_t file_id, const DecodedSource& decoded, DiagnosticEngine& diags) {
  if (decoded.encoding != SourceEncoding::Windows1252) return;
  auto at = static_cast<uint32_t>(decoded.first_bad);
  diags.Emit(DiagKind::Latin1Fallback, Span{file_id, at, at + 1}, fmt::format("0x{:02x}", decoded.bad_byte), at);
}

}  // namespace sg

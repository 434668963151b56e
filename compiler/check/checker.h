// The checker: one class over a compilation, its member functions in files
// by concern:
//
//   check.cpp           Run, the entry points (CompileFile, CompileText, ...)
//   check_decls.cpp     imports, declarations, name lookup, attrs and functions
//   check_exprs.cpp     expressions: names, calls, operators, constant folding
//   check_bodies.cpp    rule bodies: elements, operations and their arguments,
//                       split and comp parts, selectors
//   check_analyses.cpp  the start rule and the rule graph: unreachable and
//                       unused rules, recursion that does not reduce
//
// Only these files include it.
#pragma once

#include <array>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "compiler/base/project.h"
#include "compiler/check/check.h"

namespace sg::check {

namespace fs = std::filesystem;
using ir::Type;

// weakly_canonical without exceptions: an odd path (too long, invalid) is
// compared as written rather than aborting the checker (found by fuzz_derive).
std::string Canonical(const std::string& path);

size_t EditDistance(const std::string& a, const std::string& b);

std::string DidYouMean(const std::string& name, const std::vector<std::string>& candidates);

std::string Plural(int n, const char* word);

std::string ArityText(int lo, int hi);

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
  void Run();

 private:
  struct ExprCtx {
    const Module* mod = nullptr;
    const std::vector<ast::Param>* params = nullptr;
    // Index of the attr being lowered (for dependency tracking), or -1.
    int attr = -1;
  };

  struct RuleCtx {
    const Module* mod = nullptr;
    const ast::Decl* decl = nullptr;
    int rule = -1;
    // True inside parts of split/comp/setback/repeat: calls there act on smaller shapes.
    bool reducing = false;
  };

  // Operations whose keyword arguments each have their own place: the range
  // of KeywordsOf(op) indices each position takes, and how to say so.
  struct KeywordPlace {
    size_t arg;
    int lo, hi;
    const char* want;
  };

  struct Edge {
    int to;
    bool reducing;
    Span span;
  };

  // Imports (check_decls.cpp)
  void LoadImports(uint32_t file_index, const std::string& prefix, std::vector<std::string> chain, int parent = -1,
                   int import_decl = -1);
  // A failed import is reported once, at the import: names through its
  // prefix, or (an import without one) any undefined name in the importing
  // file, are not reported again.
  void FailImport(const std::string& prefix, const ast::Decl& d, int module);
  // True when an undefined name may come from an import that failed.
  bool MayComeFromFailedImport(const std::string& name, const Module& mod) const;
  static bool StdlibText(const std::string& name, std::string& text, std::string& error);

  // Declarations (check_decls.cpp)
  void Declare();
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
  void CheckParams(const ast::Decl& d);
  // The names a rule or function body sees as frame slots: its parameters,
  // then its local variables (`with (...)`), in frame order.
  const std::vector<ast::Param>* FrameNames(const ast::Decl& d);
  // Lowers `with (...)`: each local sees the parameters and the locals before it.
  std::vector<ir::ExprPtr> LowerLocals(const ast::Decl& d, const Module& mod);
  uint32_t AddSymbol(const std::string& name, const std::string& rule, Span span);

  // Name lookup (check_decls.cpp)
  // Looks a name up in the module's scope, then (for qualified names) as given.
  int Lookup(const std::unordered_map<std::string, DeclRef>& table, const std::string& name, const Module& mod) const;
  // The overload of a rule or function that takes argc arguments, else the
  // first one declared (whose arity the caller then reports).
  int LookupArity(const std::unordered_map<std::string, DeclRef>& table, const std::string& name, size_t argc,
                  const Module& mod, bool rules) const;
  const ast::Decl* DeclOf(int index, ast::DeclKind kind) const;
  std::vector<std::string> NamesOf(const std::unordered_map<std::string, DeclRef>& table) const;

  // Expressions (check_exprs.cpp)
  ir::ExprPtr Poison(Span span);
  ir::ExprPtr Const(ir::Value v, Span span);
  static bool IsConst(const ir::Expr& e) { return e.op == ir::ExprOp::Const && e.type != Type::Error; }
  static bool IsPoison(const ir::Expr& e) { return e.type == Type::Error; }
  static bool NumericType(Type t) { return t == Type::Float || t == Type::Bool || t == Type::Any; }
  ir::ExprPtr LowerExpr(const ast::Expr& e, ExprCtx& ctx);
  // CGA's comp function `comp(fe) { street.front : 5 | all : 2 }`: a float
  // array, one value per face (f) or per edge of the first face (fe), each
  // from the first selector that takes it (0 when none does).
  ir::ExprPtr LowerCompFunction(const ast::Expr& e, ExprCtx& ctx);
  // `30% : a 20% : b else : c`: percentages are numbers that sum to at most 100;
  // the value draws from the shape's random stream (an attr's or const's from
  // the start shape's, once: CGA evaluates both before any rule).
  ir::ExprPtr LowerChance(const ast::Expr& e, ExprCtx& ctx);
  // Folds an array literal or index whose operands are constant; reports why
  // it cannot be formed (mixed item types, an index outside the array).
  ir::ExprPtr FoldArrayOp(ir::ExprPtr x);
  ir::ExprPtr LowerArray(const ast::Expr& e, ExprCtx& ctx);
  ir::ExprPtr LowerIndex(const ast::Expr& e, ExprCtx& ctx);
  ir::ExprPtr LowerName(const ast::Expr& e, ExprCtx& ctx);
  // In an attr or const, a shape attribute reads the start shape (CGA
  // evaluates both once, before any rule is applied).
  ir::ExprPtr ShapeAttr(ir::ShapeAttrKind kind, Span span);
  ir::ExprPtr LowerCall(const ast::Expr& e, ExprCtx& ctx);
  ir::ExprPtr LowerBuiltinCall(const ast::Expr& e, ir::BuiltinKind b, std::vector<ir::ExprPtr> args, bool poisoned);
  static ir::ExprOp IrOp(ast::Op op);
  // The type of an operator with an array operand: `==` and `!=` compare whole
  // arrays, `&&` and `||` take none, the others apply item by item.
  Type ArrayOperatorType(const ast::Expr& e, ir::ExprOp op, const std::vector<ir::ExprPtr>& args);
  ir::ExprPtr LowerOperator(const ast::Expr& e, ExprCtx& ctx);
  Type ScalarOperatorType(const ast::Expr& e, ir::ExprOp op, const std::vector<ir::ExprPtr>& args);
  ir::ExprPtr FoldOperator(const ast::Expr& e, ir::ExprOp op, std::vector<ir::ExprPtr>& args);

  // Attributes and functions (check_decls.cpp)
  void LowerAttrs();
  // Whether a roof's `even` is given as anything but false (roofGable's
  // fourth argument, roofHip's third); overhangs and the ridge edge are
  // applied.
  static bool RoofExtrasSet(ir::OpKind op, const ir::Instr& in);
  // CGA's import semantics: an attr of an imported file takes the value of the
  // importing file's attr of the same name, unless the import protects it
  // (`(name)`, or `()` for all) or sets it (`(name = expr)`, evaluated in the
  // importing file).
  void OverrideFromImporter(int attr, const ast::Decl& d, size_t module);
  // Names in an import's `(...)` must be attrs of the imported file.
  void CheckImportArgs();
  void ApplyAnnotations(const ast::Decl& d, ir::Attr& a);
  // `@Range` listing values rather than bounds: any string, or more than two
  // unnamed values.
  static bool IsEnumerationRange(const ast::Annotation& an);
  void ReportAttrCycles();
  void LowerFunctions();

  // Rules (check_bodies.cpp)
  void LowerRules();
  bool IsStartCandidate(const ast::Decl& d) const;
  ExprCtx ExprContextOf(const RuleCtx& rc);
  ir::BodyPtr LowerBody(const ast::Body& b, RuleCtx& rc, KnownSize known);
  void LowerElement(const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known);
  bool LowerCgaOperation(const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known);
  void LowerUnknownName(const ast::Element& el, ir::Body& body, RuleCtx& rc);
  // True when a name is an attr, const or parameter visible in the rule.
  bool IsValueName(const std::string& name, const RuleCtx& rc) const;
  void LowerPartBodies(const ast::Part& p, RuleCtx& rc, std::vector<ir::BodyPtr>& out);
  // CGA block operations splitgram approximates, with a warning: splitArea
  // splits by length (the same on a rectangle), and the others (innerRectangle,
  // shapeL/U/O, setbackPerEdge, setbackToArea, splitAndSetbackPerimeter,
  // inline) give the whole shape to their first part. False for the rest.
  bool LowerApproximatedBlock(const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known);
  void AddLeaf(const ast::Element& el, ir::Body& body, RuleCtx& rc);
  void LowerRuleCall(const ast::Element& el, int rule, ir::Body& body, RuleCtx& rc);

  // Operations (check_bodies.cpp)
  static std::vector<KeywordPlace> KeywordPlacesOf(ir::OpKind op);
  // The texturing operations model uv set 0 (the colour map) only: a
  // constant other set, and setupProjection's uwFactor, are reported (W0311).
  void WarnUvSet(ir::OpKind op, const ast::Element& el, const ir::Instr& in);
  // Reports every keyword argument out of its place (E0303); true when none is.
  bool CheckKeywordPlaces(ir::OpKind op, const ast::Element& el, const ir::Instr& in);
  std::vector<std::string> KeywordsOf(ir::OpKind op) const;
  void LowerOperation(ir::OpKind op, const ast::Element& el, ir::Body& body, RuleCtx& rc, KnownSize& known);
  std::vector<const ast::Arg*> ArgsWithKeywordsReplaced(ir::OpKind op, const ast::Element& el,
                                                        std::deque<ast::Arg>& replaced);
  bool LowerOperationArgs(ir::OpKind op, const ast::Element& el, const std::vector<const ast::Arg*>& args_of,
                          ir::Instr& in, ExprCtx& ctx);
  bool LowerBlock(ir::OpKind op, const ast::Element& el, ir::Instr& in, ir::Body& body, RuleCtx& rc, KnownSize& known);
  // set(attr, value); set(material.color, c) and set(material.name, s) are
  // color(c) and material(s); the other CGA shape attributes are ignored with a warning.
  void LowerSet(const ast::Element& el, ir::Instr& in, ir::Body& body, RuleCtx& rc, KnownSize& known, ExprCtx& ctx);
  bool LowerSetShapeAttr(const std::string& name, const ast::Element& el, ir::Instr& in, ir::Body& body,
                         KnownSize& known, ExprCtx& ctx);
  void LowerSetUnknown(const std::string& name, const ast::Element& el, ir::Instr& in, ir::Body& body, RuleCtx& rc);
  bool LowerArg(ir::OpKind op, char kind, int i, const ast::Arg& a, ir::Instr& in, ExprCtx& ctx);
  std::vector<ir::SplitPart> LowerSplitParts(const std::vector<ast::Part>& parts, ir::Axis axis, RuleCtx& rc,
                                             const KnownSize& known, bool in_repeat);
  void CheckSplitFit(const ir::Instr& in, const KnownSize& known, const ast::Element& el);
  void UpdateKnownSize(const ir::Instr& in, KnownSize& known);
  // The selector a word names for comp or setback (`front`, `world.up`,
  // `street.side`); false when it names none.
  static bool SelectorOfWord(const std::string& written, ir::OpKind op, bool edges, ir::SelectorCase& sc);
  void ReportBadSelector(ir::OpKind op, const ast::Expr* key, Span span);
  std::vector<ir::SelectorCase> LowerSelectorCases(ir::OpKind op, const std::vector<ast::Part>& parts, RuleCtx& rc,
                                                   const KnownSize& known, bool edges);

  // Start rule and rule graph (check_analyses.cpp)
  void ChooseStartRule();
  // `@StartScope(x=, y=, z=)` on the start rule records the start shape (the
  // extractor writes it, so that a grammar reproduces its model with no
  // flags); `@Extracted(name=value, ...)` records the parameters it came from.
  void ReadStartAnnotations(const ast::Decl& d);
  // `@StartLot("x,z x,z ...")`: the footprint the start rule was extracted on
  // (at least 3 points, each coordinate a finite number within 1e9).
  void ReadStartLot(const ast::Annotation& an);
  void AnalyseRuleGraph();
  // A cycle made only of calls outside split/comp/setback/repeat parts re-derives
  // a shape of the same size for ever.
  void ReportNonReducingCycles();
  void ReportUnusedValues();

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

}  // namespace sg::check

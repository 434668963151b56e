#include "compiler/ast/ast_dump.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace sg::ast {

namespace {

class Dumper {
 public:
  Dumper(const File& f, const SourceManager& sm) : file_(f), sm_(sm) {}

  std::string Run() {
    for (const Decl& d : file_.decls) DumpDecl(d);
    return out_;
  }

 private:
  std::string At(const Span& s) const {
    if (!s.valid() || s.file >= sm_.size()) return "?";
    LineCol lc = sm_.file(s.file).Locate(s.begin);
    return fmt::format("{}:{}", lc.line, lc.col);
  }
  void Line(int depth, const std::string& text) {
    out_.append(static_cast<size_t>(depth) * 2, ' ');
    out_ += text;
    out_ += '\n';
  }
  static const char* DeclName(DeclKind k) {
    switch (k) {
      case DeclKind::Version:
        return "version";
      case DeclKind::Import:
        return "import";
      case DeclKind::Style:
        return "style";
      case DeclKind::Attr:
        return "attr";
      case DeclKind::Const:
        return "const";
      case DeclKind::Function:
        return "function";
      case DeclKind::Rule:
        return "rule";
    }
    return "?";
  }
  void DumpDecl(const Decl& d) {
    std::string params;
    for (size_t i = 0; i < d.params.size(); ++i) params += (i ? ", " : "") + d.params[i].name;
    Line(0, fmt::format("{} {} {}{}{} @{}", DeclName(d.kind), d.name, d.text.empty() ? "" : "\"" + d.text + "\"",
                        d.has_params ? "(" + params + ")" : "", "", At(d.span)));
    for (const Annotation& a : d.annotations) {
      Line(1, fmt::format("annotation @{} ({} args) @{}", a.name, a.args.size(), At(a.span)));
      for (const AnnotationArg& arg : a.args) {
        Line(2, fmt::format("arg {}", arg.key.empty() ? "_" : arg.key));
        DumpExpr(*arg.value, 3);
      }
    }
    for (const LocalVar& v : d.locals) {
      Line(1, fmt::format("local {} @{}", v.name, At(v.span)));
      DumpExpr(*v.value, 2);
    }
    if (d.value) DumpExpr(*d.value, 1);
    if (d.body) DumpBody(*d.body, 1);
  }
  void DumpExpr(const Expr& e, int depth) {
    switch (e.kind) {
      case ExprKind::Number:
        Line(depth, fmt::format("number {} @{}", e.text, At(e.span)));
        break;
      case ExprKind::String:
        Line(depth, fmt::format("string \"{}\" @{}", e.text, At(e.span)));
        break;
      case ExprKind::Bool:
        Line(depth, fmt::format("bool {} @{}", e.boolean ? "true" : "false", At(e.span)));
        break;
      case ExprKind::Name:
        Line(depth, fmt::format("name {} @{}", e.text, At(e.span)));
        break;
      case ExprKind::Call:
        Line(depth, fmt::format("call {} @{}", e.text, At(e.span)));
        break;
      case ExprKind::CompFunction:
        Line(depth, fmt::format("comp function {} @{}", e.text, At(e.span)));
        break;
      case ExprKind::Unary:
      case ExprKind::Binary:
        Line(depth, fmt::format("op {} @{}", OpSpelling(e.op), At(e.span)));
        break;
      case ExprKind::Ternary:
        Line(depth, fmt::format("ternary @{}", At(e.span)));
        break;
      case ExprKind::Array:
        Line(depth, fmt::format("array {} @{}", fmt::join(e.row_sizes, ";"), At(e.span)));
        break;
      case ExprKind::Index:
        Line(depth, fmt::format("index @{}", At(e.span)));
        break;
      case ExprKind::Chance:
        Line(depth, fmt::format("chance @{}", At(e.span)));
        break;
      case ExprKind::Error:
        Line(depth, fmt::format("error @{}", At(e.span)));
        break;
    }
    for (const auto& a : e.args) DumpExpr(*a, depth + 1);
  }
  void DumpBody(const Body& b, int depth) {
    switch (b.kind) {
      case Body::Kind::Sequence:
        Line(depth, fmt::format("sequence @{}", At(b.span)));
        for (const Element& el : b.elements) DumpElement(el, depth + 1);
        break;
      case Body::Kind::Case:
      case Body::Kind::Stochastic:
        Line(depth, fmt::format("{} @{}", b.kind == Body::Kind::Case ? "case" : "stochastic", At(b.span)));
        for (const Branch& br : b.branches) {
          Line(depth + 1, fmt::format("branch @{}", At(br.span)));
          DumpExpr(*br.guard, depth + 2);
          DumpBody(*br.body, depth + 2);
        }
        if (b.otherwise) {
          Line(depth + 1, "else");
          DumpBody(*b.otherwise, depth + 2);
        }
        break;
    }
  }
  void DumpParts(const std::vector<Part>& parts, int depth) {
    for (const Part& p : parts) {
      if (p.kind == Part::Kind::Group) {
        Line(depth, fmt::format("group* @{}", At(p.span)));
        DumpParts(p.group, depth + 1);
        continue;
      }
      const char* k = p.size_kind == SizeKind::Floating ? "~" : p.size_kind == SizeKind::Relative ? "'" : "";
      Line(depth, fmt::format("part {}@{}", p.key ? k : "bare ", At(p.span)));
      if (p.key) DumpExpr(*p.key, depth + 1);
      DumpBody(*p.body, depth + 1);
    }
  }
  void DumpElement(const Element& el, int depth) {
    switch (el.kind) {
      case ElementKind::Nil:
        Line(depth, fmt::format("NIL @{}", At(el.span)));
        return;
      case ElementKind::Push:
        Line(depth, fmt::format("push @{}", At(el.span)));
        for (const Element& c : el.children) DumpElement(c, depth + 1);
        return;
      case ElementKind::Call:
        break;
    }
    Line(depth, fmt::format("element {}{}{} @{}", el.name, el.leaf ? "." : "", el.repeat ? " *" : "", At(el.span)));
    for (const Arg& a : el.args) {
      Line(depth + 1, a.relative ? "arg '" : "arg");
      DumpExpr(*a.value, depth + 2);
    }
    DumpParts(el.parts, depth + 1);
  }

  const File& file_;
  const SourceManager& sm_;
  std::string out_;
};

}  // namespace

std::string Dump(const File& file, const SourceManager& sm) { return Dumper(file, sm).Run(); }

}  // namespace sg::ast

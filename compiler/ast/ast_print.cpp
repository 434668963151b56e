#include "compiler/ast/ast_print.h"

#include <fmt/format.h>

#include <algorithm>

namespace sg::ast {

namespace {

std::string Escape(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += c;
    }
  }
  return out + "\"";
}

std::string NumberText(const Expr& e) {
  if (e.text.empty()) {
    return fmt::format("{}", e.number);
  }
  return e.text[0] == '.' ? "0" + e.text : e.text;
}

constexpr int kTernaryPrecedence = 0;
// `parent` for a place that takes a whole CGA value (an attr or function value,
// an argument, parentheses), where `case` and chance values need no parentheses.
constexpr int kValue = -1;

std::string ExprText(const Expr& e, int parent, bool right_operand);

// The percentage of a chance branch: after the first, a number or a name, or in
// parentheses (grammar/splitgram.g4: chanceOdds).
std::string OddsText(const Expr& odds, bool first) {
  if (first || odds.kind == ExprKind::Number || odds.kind == ExprKind::Name) return ExprText(odds, 7, false);
  return "(" + ExprText(odds, 0, false) + ")";
}

std::string ExprText(const Expr& e, int parent, bool right_operand) {
  switch (e.kind) {
    case ExprKind::Number:
      return NumberText(e);
    case ExprKind::String:
      return Escape(e.text);
    case ExprKind::Bool:
      return e.boolean ? "true" : "false";
    case ExprKind::Name:
      return e.text;
    case ExprKind::Call: {
      std::string s = e.text + "(";
      for (size_t i = 0; i < e.args.size(); ++i) s += (i ? ", " : "") + ExprText(*e.args[i], kValue, false);
      return s + ")";
    }
    case ExprKind::CompFunction: {
      std::string s = e.text + "(" + ExprText(*e.args[0], kValue, false) + ") {";
      for (size_t i = 1; i + 1 < e.args.size(); i += 2) {
        bool merged = (i - 1) / 2 < e.part_merged.size() && e.part_merged[(i - 1) / 2];
        s += std::string(i > 1 ? " |" : "") + " " + ExprText(*e.args[i], kValue, false) + (merged ? " = " : " : ") +
             ExprText(*e.args[i + 1], kValue, false);
      }
      return s + " }";
    }
    case ExprKind::Unary: {
      std::string inner = ExprText(*e.args[0], OpPrecedence(e.op), false);
      return std::string(OpSpelling(e.op)) + inner;
    }
    case ExprKind::Binary: {
      int p = OpPrecedence(e.op);
      std::string s = ExprText(*e.args[0], p, false) + " " + OpSpelling(e.op) + " " + ExprText(*e.args[1], p, true);
      bool wrap = p < parent || (p == parent && right_operand);
      return wrap ? "(" + s + ")" : s;
    }
    case ExprKind::Ternary: {
      if (e.case_form) {
        // CGA's `case c : a case d : b else : z`, a chain of else branches.
        std::string s;
        const Expr* cur = &e;
        while (cur->kind == ExprKind::Ternary && cur->case_form) {
          s += "case " + ExprText(*cur->args[0], 0, false) + " : " + ExprText(*cur->args[1], kValue, false) + " ";
          cur = cur->args[2].get();
        }
        s += "else : " + ExprText(*cur, kValue, false);
        return parent > kValue ? "(" + s + ")" : s;
      }
      std::string s = ExprText(*e.args[0], 1, false) + " ? " + ExprText(*e.args[1], 0, false) + " : " +
                      ExprText(*e.args[2], 0, true);
      return parent > kTernaryPrecedence ? "(" + s + ")" : s;
    }
    case ExprKind::Chance: {
      std::string s;
      for (size_t i = 0; i + 1 < e.args.size(); i += 2) {
        s += OddsText(*e.args[i], i == 0) + "% : " + ExprText(*e.args[i + 1], kValue, false) + " ";
      }
      s += "else : " + ExprText(*e.args.back(), kValue, false);
      return parent > kValue ? "(" + s + ")" : s;
    }
    case ExprKind::Array: {
      std::string s = "[";
      size_t k = 0;
      for (size_t r = 0; r < e.row_sizes.size(); ++r) {
        if (r) s += "; ";
        for (uint32_t c = 0; c < e.row_sizes[r] && k < e.args.size(); ++c, ++k) {
          s += (c ? ", " : "") + ExprText(*e.args[k], 0, false);
        }
      }
      return s + "]";
    }
    case ExprKind::Index: {
      const Expr& base = *e.args[0];
      // Indexing binds tighter than any operator: `(-a)[0]` keeps its parentheses.
      // (A case or chance value wraps itself.)
      bool operand = base.kind == ExprKind::Unary || base.kind == ExprKind::Binary ||
                     (base.kind == ExprKind::Ternary && !base.case_form);
      std::string s = ExprText(base, 0, false);
      if (operand) s = "(" + s + ")";
      s += "[";
      for (size_t i = 1; i < e.args.size(); ++i) s += (i > 1 ? ", " : "") + ExprText(*e.args[i], 0, false);
      return s + "]";
    }
    case ExprKind::Error:
      return "<error>";
  }
  return "";
}

// An argument or split size after `'` or `~`: anything but an atom in parentheses.
std::string Prefixed(const char* prefix, const Expr& e) {
  bool atom = e.kind == ExprKind::Number || e.kind == ExprKind::Name || e.kind == ExprKind::Call ||
              e.kind == ExprKind::String || e.kind == ExprKind::Bool || e.kind == ExprKind::Array ||
              e.kind == ExprKind::Index;
  std::string s = ExprText(e, 0, false);
  return std::string(prefix) + (atom ? s : "(" + s + ")");
}

class Printer {
 public:
  Printer(const File& f, const SourceFile& src, const PrintOptions& o) : file_(f), src_(src), opt_(o) {}

  std::string Run() {
    for (size_t i = 0; i < file_.decls.size(); ++i) {
      const Decl& d = file_.decls[i];
      TopLevelComments(d.span.begin);
      if (!out_.empty() && BlankBefore(d.span.begin)) Blank();
      PrintDecl(d);
    }
    TopLevelComments(static_cast<uint32_t>(src_.text().size()) + 1);
    std::string text;
    for (const std::string& l : out_) {
      std::string line = l;
      while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.pop_back();
      text += line + "\n";
    }
    // Trim blank lines at the end.
    while (text.size() >= 2 && text[text.size() - 1] == '\n' && text[text.size() - 2] == '\n') text.pop_back();
    return text;
  }

 private:
  // ---- Comments ------------------------------------------------------------

  const std::vector<Comment>& comments() const { return file_.comments; }

  bool HasCommentWithin(const Span& s) const {
    for (const Comment& c : comments()) {
      if (c.span.begin >= s.begin && c.span.begin < s.end) return true;
    }
    return false;
  }

  // True when the source has an empty line between the last printed text and offset.
  bool BlankBefore(uint32_t offset) const {
    if (last_end_ == 0 || offset <= last_end_) return false;
    int newlines = 0;
    for (uint32_t i = last_end_; i < offset && i < src_.text().size(); ++i) {
      char c = src_.text()[i];
      if (c == '\n') {
        if (++newlines >= 2) return true;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        newlines = 0;
      }
    }
    return false;
  }

  void Blank() {
    if (!out_.empty() && !out_.back().empty()) out_.push_back("");
  }

  void EmitComment(const Comment& c, int indent) {
    // A block comment keeps its own lines, re-indented from its first.
    std::string text = c.text;
    size_t start = 0;
    bool first = true;
    LineCol lc = src_.Locate(c.span.begin);
    size_t strip = lc.col > 0 ? lc.col - 1 : 0;
    while (start <= text.size()) {
      size_t nl = text.find('\n', start);
      std::string line = text.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
      if (!first) {
        size_t k = 0;
        while (k < strip && k < line.size() && (line[k] == ' ' || line[k] == '\t')) ++k;
        line = line.substr(k);
      }
      out_.push_back(std::string(first ? static_cast<size_t>(indent) * 2 : static_cast<size_t>(indent) * 2, ' ') + line);
      first = false;
      if (nl == std::string::npos) break;
      start = nl + 1;
    }
    last_end_ = std::max(last_end_, c.span.end);
  }

  void TopLevelComments(uint32_t before) {
    while (next_ < comments().size() && comments()[next_].span.begin < before) {
      const Comment& c = comments()[next_++];
      if (!out_.empty() && BlankBefore(c.span.begin)) Blank();
      EmitComment(c, 0);
    }
  }

  void CommentsBefore(uint32_t before, int indent) {
    while (next_ < comments().size() && comments()[next_].span.begin < before) {
      EmitComment(comments()[next_++], indent);
    }
  }

  // A comment after the last printed text on the same source line stays on its line.
  void TrailingComment(uint32_t end) {
    if (next_ >= comments().size() || end == 0) return;
    const Comment& c = comments()[next_];
    if (c.span.begin < end || c.text.find('\n') != std::string::npos) return;
    for (uint32_t i = end; i < c.span.begin; ++i) {
      char ch = src_.text()[i];
      if (ch != ' ' && ch != '\t') return;
    }
    out_.back() += "  " + c.text;
    last_end_ = std::max(last_end_, c.span.end);
    ++next_;
  }

  void Emit(int indent, const std::string& text, Span span) {
    CommentsBefore(span.begin, indent);
    out_.push_back(std::string(static_cast<size_t>(indent) * 2, ' ') + text);
    last_end_ = std::max(last_end_, span.end);
    TrailingComment(span.end);
  }

  // ---- Declarations ------------------------------------------------------------

  uint32_t KeywordStart(const Decl& d) const {
    const char* kw = d.kind == DeclKind::Attr ? "attr" : d.kind == DeclKind::Const ? "const"
                     : d.kind == DeclKind::Import ? "import" : nullptr;
    if (kw == nullptr || !d.name_span.valid()) {
      return d.name_span.valid() ? d.name_span.begin : d.annotations.back().span.end;
    }
    size_t at = src_.text().rfind(kw, d.name_span.begin);
    return at == std::string::npos || at < d.annotations.back().span.end ? d.name_span.begin : static_cast<uint32_t>(at);
  }

  std::string AnnotationText(const Annotation& a) {
    std::string s = "@" + a.name;
    if (!a.has_parens && a.args.empty()) return s;
    s += "(";
    for (size_t i = 0; i < a.args.size(); ++i) {
      s += i ? ", " : "";
      if (!a.args[i].key.empty()) s += a.args[i].key + "=";
      s += ExprText(*a.args[i].value, 0, false);
    }
    return s + ")";
  }

  // `(a, b)` and CGA's local variables ` with (x := 1; y := 2)`.
  std::string ParamsText(const Decl& d) {
    std::string s;
    if (d.has_params) {
      s = "(";
      for (size_t i = 0; i < d.params.size(); ++i) s += (i ? ", " : "") + d.params[i].name;
      s += ")";
    }
    if (!d.locals.empty()) {
      s += " with (";
      for (size_t i = 0; i < d.locals.size(); ++i) {
        s += (i ? "; " : "") + d.locals[i].name + " := " + PrintValue(*d.locals[i].value);
      }
      s += ")";
    }
    return s;
  }

  void PrintDecl(const Decl& d) {
    for (const Annotation& a : d.annotations) Emit(0, AnnotationText(a), a.span);
    // The declaration's own line starts at its keyword or name, so comments
    // between its annotations and it stay between them.
    Span rest = d.span;
    if (!d.annotations.empty()) rest.begin = KeywordStart(d);
    switch (d.kind) {
      case DeclKind::Version:
        Emit(0, "version " + Escape(d.text), rest);
        return;
      case DeclKind::Import: {
        std::string args;
        if (d.has_import_args) {
          for (size_t i = 0; i < d.import_args.size(); ++i) {
            const ImportArg& a = d.import_args[i];
            args += (i ? ", " : "") + a.name + (a.value ? " = " + PrintExpr(*a.value) : "");
          }
          args = " (" + args + ")";
        }
        Emit(0, "import " + (d.name.empty() ? "" : d.name + " : ") + Escape(d.text) + args, rest);
        return;
      }
      case DeclKind::Style:
        Emit(0, "style " + d.name, rest);
        return;
      case DeclKind::Attr:
      case DeclKind::Const:
        EmitValue(std::string(d.kind == DeclKind::Attr ? "attr " : "const ") + d.name, *d.value, rest);
        return;
      case DeclKind::Function:
        EmitValue(d.name + ParamsText(d), *d.value, rest);
        return;
      case DeclKind::Rule:
        PrintRule(d, rest);
        return;
    }
  }

  static bool Branching(const Expr& e) { return (e.kind == ExprKind::Ternary && e.case_form) || e.kind == ExprKind::Chance; }

  // True when a branch's value branches again (the else chain of a case does not count).
  static bool NestedBranching(const Expr& e) {
    if (e.kind == ExprKind::Chance) {
      for (size_t i = 1; i < e.args.size(); i += 2) {
        if (Branching(*e.args[i])) return true;
      }
      return Branching(*e.args.back());
    }
    const Expr* cur = &e;
    while (cur->kind == ExprKind::Ternary && cur->case_form) {
      if (Branching(*cur->args[1])) return true;
      cur = cur->args[2].get();
    }
    return cur->kind == ExprKind::Chance;
  }

  // An attr, const or function value: on one line when it fits, has no nested
  // branches and no comment inside; otherwise CGA's layout, a branch a line.
  void EmitValue(const std::string& head, const Expr& value, Span span) {
    std::string one = head + " = " + PrintValue(value);
    if (!Branching(value) || (!NestedBranching(value) && one.size() <= static_cast<size_t>(opt_.width) &&
                              !HasCommentWithin(value.span))) {
      Emit(0, one, span);
      return;
    }
    Emit(0, head + " =", Span{span.file, span.begin, span.begin});
    EmitBranches(value, 1);
    last_end_ = std::max(last_end_, span.end);
  }

  // One line per branch; a branch whose value branches again puts it below, indented.
  void EmitBranches(const Expr& e, int indent) {
    auto branch = [&](const std::string& label, const Expr* guard, const Expr& value) {
      uint32_t begin = guard ? guard->span.begin : value.span.begin;
      if (Branching(value)) {
        Emit(indent, label, Span{value.span.file, begin, guard ? guard->span.end : begin});
        EmitBranches(value, indent + 1);
      } else {
        Emit(indent, label + " " + PrintValue(value), Span{value.span.file, begin, value.span.end});
      }
    };
    if (e.kind == ExprKind::Chance) {
      for (size_t i = 0; i + 1 < e.args.size(); i += 2) {
        branch(OddsText(*e.args[i], i == 0) + "% :", e.args[i].get(), *e.args[i + 1]);
      }
      branch("else :", nullptr, *e.args.back());
      return;
    }
    const Expr* cur = &e;
    while (cur->kind == ExprKind::Ternary && cur->case_form) {
      branch("case " + PrintExpr(*cur->args[0]) + " :", cur->args[0].get(), *cur->args[1]);
      cur = cur->args[2].get();
    }
    branch("else :", nullptr, *cur);
  }

  void PrintRule(const Decl& d, Span span) {
    std::string head = d.name + ParamsText(d) + " -->";
    const Body& b = *d.body;
    if (!HasCommentWithin(span)) {
      std::string inline_body;
      if (InlineBody(b, inline_body) && head.size() + 1 + inline_body.size() <= static_cast<size_t>(opt_.width)) {
        Emit(0, inline_body.empty() ? head : head + " " + inline_body, span);
        return;
      }
    }
    Emit(0, head, Span{span.file, span.begin, b.span.begin > span.begin ? b.span.begin : span.begin});
    BrokenBody(b, 1);
  }

  // ---- Bodies --------------------------------------------------------------------

  // The one-line form of a body, if it has one.
  bool InlineBody(const Body& b, std::string& out) {
    switch (b.kind) {
      case Body::Kind::Sequence:
        if (std::any_of(b.elements.begin(), b.elements.end(), [&](const Element& e) { return NeedsBreak(e); })) {
          return false;
        }
        out = InlineSequence(b.elements);
        return true;
      case Body::Kind::Case:
      case Body::Kind::Stochastic: {
        if (b.branches.size() + (b.otherwise ? 1 : 0) > 2) return false;
        std::string s;
        for (const Branch& br : b.branches) {
          std::string inner;
          if (!InlineBody(*br.body, inner) || br.body->kind != Body::Kind::Sequence) return false;
          s += (s.empty() ? "" : " ") + BranchHead(b, br) + " " + inner;
        }
        if (b.otherwise) {
          std::string inner;
          if (!InlineBody(*b.otherwise, inner) || b.otherwise->kind != Body::Kind::Sequence) return false;
          s += " else : " + inner;
        }
        out = s;
        return true;
      }
    }
    return false;
  }

  std::string BranchHead(const Body& b, const Branch& br) {
    if (b.kind == Body::Kind::Case) return "case " + PrintExpr(*br.guard) + " :";
    return ExprText(*br.guard, 7, false) + "% :";
  }

  void BrokenBody(const Body& b, int indent) {
    if (b.kind == Body::Kind::Sequence) {
      BrokenSequence(b.elements, indent, b.span);
      return;
    }
    for (const Branch& br : b.branches) BrokenBranch(BranchHead(b, br), *br.body, indent, br.span);
    if (b.otherwise) BrokenBranch("else :", *b.otherwise, indent, b.otherwise->span);
  }

  void BrokenBranch(const std::string& head, const Body& body, int indent, Span span) {
    std::string inner;
    if (!HasCommentWithin(body.span) && body.kind == Body::Kind::Sequence && InlineBody(body, inner) &&
        static_cast<size_t>(indent * 2) + head.size() + 1 + inner.size() <= static_cast<size_t>(opt_.width)) {
      Emit(indent, inner.empty() ? head : head + " " + inner, span);
      return;
    }
    Emit(indent, head, Span{span.file, span.begin, body.span.begin > span.begin ? body.span.begin : span.begin});
    BrokenBody(body, indent + 1);
  }

  std::string InlineSequence(const std::vector<Element>& elements) {
    std::string s;
    for (const Element& el : elements) s += (s.empty() ? "" : " ") + InlineElement(el);
    return s;
  }

  std::string ArgsText(const Element& el) {
    if (!el.has_parens) return "";
    std::string s = "(";
    for (size_t i = 0; i < el.args.size(); ++i) {
      s += i ? ", " : "";
      const Arg& a = el.args[i];
      s += a.relative ? Prefixed("'", *a.value) : a.floating ? Prefixed("~", *a.value) : PrintValue(*a.value);
    }
    return s + ")";
  }

  // A part's size or selector and its `:` or `=`; nothing for a bare part.
  std::string PartHead(const Part& p) { return p.key ? PartKey(p) + (p.merged ? " =" : " :") : std::string(); }

  std::string PartKey(const Part& p) {
    if (!p.key) return "";
    switch (p.size_kind) {
      case SizeKind::Floating:
        return Prefixed("~", *p.key);
      case SizeKind::Relative:
        return Prefixed("'", *p.key);
      case SizeKind::Absolute:
        return PrintExpr(*p.key);
    }
    return "";
  }

  std::string InlinePart(const Part& p) {
    if (p.kind == Part::Kind::Group) {
      std::string s;
      for (const Part& q : p.group) s += (s.empty() ? "" : " | ") + InlinePart(q);
      return "{ " + s + " }*";
    }
    // Only called where NeedsBreak is false, so the body has a one-line form.
    std::string body;
    InlineBody(*p.body, body);
    std::string head = PartHead(p);
    return head + (body.empty() || head.empty() ? "" : " ") + body;
  }

  std::string InlineElement(const Element& el) {
    switch (el.kind) {
      case ElementKind::Nil:
        return "NIL";
      case ElementKind::Push:
        return "[ " + InlineSequence(el.children) + " ]";
      case ElementKind::Call:
        break;
    }
    std::string s = el.name + ArgsText(el) + (el.leaf ? "." : "");
    if (el.has_block) {
      std::string parts;
      for (const Part& p : el.parts) parts += (parts.empty() ? "" : " | ") + InlinePart(p);
      s += " { " + parts + " }" + (el.repeat ? "*" : "");
    }
    return s;
  }

  bool Fits(int indent, const std::string& text) const {
    return static_cast<size_t>(indent * 2) + text.size() <= static_cast<size_t>(opt_.width);
  }

  bool NeedsBreak(const Element& el) const {
    if (el.kind == ElementKind::Push) {
      return std::any_of(el.children.begin(), el.children.end(), [&](const Element& c) { return NeedsBreak(c); });
    }
    if (!el.has_block) return false;
    for (const Part& p : el.parts) {
      if (PartNeedsBreak(p)) return true;
    }
    return false;
  }

  bool PartNeedsBreak(const Part& p) const {
    if (p.kind == Part::Kind::Group) {
      return std::any_of(p.group.begin(), p.group.end(), [&](const Part& q) { return PartNeedsBreak(q); });
    }
    return p.body->kind != Body::Kind::Sequence;
  }

  // Simple elements share a line; a block that does not fit (or holds a
  // comment or a branching body) takes several.
  void BrokenSequence(const std::vector<Element>& elements, int indent, Span span) {
    std::string line;
    Span line_span{span.file, span.begin, span.begin};
    auto flush = [&] {
      if (!line.empty()) Emit(indent, line, line_span);
      line.clear();
    };
    for (const Element& el : elements) {
      std::string text = InlineElement(el);
      bool whole = !NeedsBreak(el) && !HasCommentWithin(el.span) && Fits(indent, line.empty() ? text : line + " " + text);
      if (whole) {
        if (line.empty()) line_span.begin = el.span.begin;
        line += (line.empty() ? "" : " ") + text;
        line_span.end = el.span.end;
        continue;
      }
      if (!NeedsBreak(el) && !HasCommentWithin(el.span) && Fits(indent, text)) {
        flush();
        line = text;
        line_span = el.span;
        continue;
      }
      flush();
      BrokenElement(el, indent);
    }
    flush();
  }

  void BrokenElement(const Element& el, int indent) {
    if (el.kind == ElementKind::Push) {
      Emit(indent, "[", Span{el.span.file, el.span.begin, el.span.begin + 1});
      BrokenSequence(el.children, indent + 1, el.span);
      Emit(indent, "]", Span{el.span.file, el.span.end - 1, el.span.end});
      return;
    }
    std::string head = el.name + ArgsText(el) + (el.leaf ? "." : "");
    if (!el.has_block) {
      Emit(indent, head, el.span);
      return;
    }
    uint32_t first = el.parts.empty() ? el.span.end : el.parts.front().span.begin;
    Emit(indent, head + " {", Span{el.span.file, el.span.begin, first});
    BrokenParts(el.parts, indent + 1);
    Emit(indent, std::string("}") + (el.repeat ? "*" : ""), Span{el.span.file, el.span.end - 1, el.span.end});
  }

  void BrokenParts(const std::vector<Part>& parts, int indent) {
    for (size_t i = 0; i < parts.size(); ++i) {
      const Part& p = parts[i];
      std::string lead = i == 0 ? "  " : "| ";
      if (p.kind == Part::Kind::Group) {
        std::string inl = InlinePart(p);
        if (!PartNeedsBreak(p) && !HasCommentWithin(p.span) && Fits(indent, lead + inl)) {
          Emit(indent, lead + inl, p.span);
        } else {
          uint32_t first = p.group.empty() ? p.span.end : p.group.front().span.begin;
          Emit(indent, lead + "{", Span{p.span.file, p.span.begin, first});
          BrokenParts(p.group, indent + 2);
          Emit(indent + 1, "}*", Span{p.span.file, p.span.end - 1, p.span.end});
        }
        continue;
      }
      // A bare part's body follows the lead (`| Tree`) as a sized part's follows its `:`.
      std::string key = p.key ? lead + PartHead(p) : lead.substr(0, lead.size() - 1);
      std::string body;
      if (!HasCommentWithin(p.span) && p.body->kind == Body::Kind::Sequence && InlineBody(*p.body, body) &&
          !std::any_of(p.body->elements.begin(), p.body->elements.end(), [&](const Element& e) { return NeedsBreak(e); }) &&
          Fits(indent, key + " " + body)) {
        Emit(indent, body.empty() ? key : key + " " + body, p.span);
        continue;
      }
      Emit(indent, key, Span{p.span.file, p.span.begin, p.body->span.begin > p.span.begin ? p.body->span.begin : p.span.begin});
      BrokenBody(*p.body, indent + 2);
    }
  }

  const File& file_;
  const SourceFile& src_;
  PrintOptions opt_;
  std::vector<std::string> out_;
  size_t next_ = 0;
  uint32_t last_end_ = 0;
};

}  // namespace

std::string PrintExpr(const Expr& e) { return ExprText(e, 0, false); }

std::string PrintValue(const Expr& e) { return ExprText(e, kValue, false); }

std::string Print(const File& file, const SourceFile& source, const PrintOptions& options) {
  return Printer(file, source, options).Run();
}

}  // namespace sg::ast

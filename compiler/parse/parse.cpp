#include "compiler/parse/parse.h"

#include <antlr4-runtime.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "splitgramLexer.h"
#include "splitgramParser.h"

namespace sg {

namespace {

using P = splitgramParser;

// Turns ANTLR's syntax errors into diagnostics; never throws.
class DiagListener : public antlr4::BaseErrorListener {
 public:
  DiagListener(const SourceFile& file, uint32_t file_id, DiagnosticEngine& diags)
      : file_(file), file_id_(file_id), diags_(diags) {}

  void syntaxError(antlr4::Recognizer*, antlr4::Token* tok, size_t line, size_t col,
                   const std::string& msg, std::exception_ptr) override {
    Span span{file_id_, 0, 0};
    std::string seen;
    if (tok != nullptr && tok->getType() != antlr4::Token::EOF) {
      span.begin = static_cast<uint32_t>(tok->getStartIndex());
      span.end = static_cast<uint32_t>(tok->getStopIndex() + 1);
      seen = fmt::format("unexpected `{}`", tok->getText());
    } else if (tok != nullptr) {
      span.begin = span.end = static_cast<uint32_t>(file_.text().size());
      seen = "unexpected end of file";
    } else {
      span.begin = file_.OffsetOf({static_cast<uint32_t>(line), static_cast<uint32_t>(col + 1)});
      span.end = span.begin + 1;
      seen = "unexpected input";
    }
    // One error per line: ANTLR's recovery often reports the same mistake twice.
    uint32_t at_line = file_.Locate(span.begin).line;
    if (at_line == last_line_) {
      return;
    }
    last_line_ = at_line;
    std::string expected;
    size_t pos = msg.find("expecting ");
    if (pos != std::string::npos) {
      std::string set = Friendly(msg.substr(pos + 10));
      if (!set.empty()) {
        expected = "; expected " + set;
      }
    }
    diags_.Emit(DiagKind::SyntaxError, span, seen + expected);
  }

 private:
  // ANTLR prints token sets as {'(', ID, ...}; a short set helps, a long one is noise.
  static std::string Friendly(std::string set) {
    if (std::count(set.begin(), set.end(), ',') >= 5) {
      return {};
    }
    std::string out;
    for (char c : set) {
      out += c == '\'' ? '`' : c;
    }
    size_t eof = out.find("<EOF>");
    if (eof != std::string::npos) {
      out.replace(eof, 5, "end of file");
    }
    if (out.size() > 1 && out.front() == '{' && out.back() == '}') {
      out = out.substr(1, out.size() - 2);
    }
    return out;
  }

  const SourceFile& file_;
  uint32_t file_id_;
  DiagnosticEngine& diags_;
  uint32_t last_line_ = 0;
};

// Deepest nesting of (), [] and {} outside strings and comments.
std::pair<int, size_t> MaxNesting(const std::string& s) {
  int depth = 0;
  int best = 0;
  size_t where = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == '"') {
      for (++i; i < s.size() && s[i] != '"' && s[i] != '\n'; ++i) {
        if (s[i] == '\\') {
          ++i;
        }
      }
    } else if (c == '#' || (c == '/' && i + 1 < s.size() && s[i + 1] == '/')) {
      while (i < s.size() && s[i] != '\n') {
        ++i;
      }
    } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      size_t e = s.find("*/", i + 2);
      i = e == std::string::npos ? s.size() : e + 1;
    } else if (c == '(' || c == '[' || c == '{') {
      if (++depth > best) {
        best = depth;
        where = i;
      }
    } else if (c == ')' || c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
  return {best, where};
}

// Depth of a parse tree, found without recursion.
int DeepestNode(antlr4::tree::ParseTree* root) {
  std::vector<std::pair<antlr4::tree::ParseTree*, int>> stack = {{root, 1}};
  int best = 0;
  while (!stack.empty()) {
    auto [node, depth] = stack.back();
    stack.pop_back();
    best = std::max(best, depth);
    for (auto* child : node->children) stack.push_back({child, depth + 1});
  }
  return best;
}

std::string DecodeString(const std::string& quoted) {
  std::string out;
  size_t end = quoted.size();
  if (end >= 2 && quoted.back() == '"') {
    --end;
  }
  for (size_t i = 1; i < end; ++i) {
    char c = quoted[i];
    if (c == '\\' && i + 1 < end) {
      char e = quoted[++i];
      switch (e) {
        case 'n':
          out += '\n';
          break;
        case 't':
          out += '\t';
          break;
        default:
          out += e;
      }
    } else {
      out += c;
    }
  }
  return out;
}

class Builder {
 public:
  Builder(uint32_t file_id, DiagnosticEngine& diags) : file_id_(file_id), diags_(diags) {}

  ast::File BuildFile(P::FileContext* ctx, const std::vector<P::ItemContext*>& skip) {
    ast::File file;
    file.file_id = file_id_;
    for (P::ItemContext* item : ctx->item()) {
      if (std::find(skip.begin(), skip.end(), item) != skip.end()) {
        continue;
      }
      if (auto d = BuildItem(item)) {
        file.decls.push_back(std::move(*d));
      }
    }
    return file;
  }

 private:
  Span SpanOf(antlr4::ParserRuleContext* ctx) const {
    if (ctx == nullptr || ctx->getStart() == nullptr) {
      return {file_id_, 0, 0};
    }
    auto* start = ctx->getStart();
    auto* stop = ctx->getStop();
    uint32_t b = static_cast<uint32_t>(start->getStartIndex());
    uint32_t e = b;
    if (stop != nullptr && stop->getTokenIndex() >= start->getTokenIndex() &&
        stop->getType() != antlr4::Token::EOF) {
      e = static_cast<uint32_t>(stop->getStopIndex() + 1);
    }
    return {file_id_, b, std::max(b, e)};
  }

  Span SpanOf(antlr4::tree::TerminalNode* node) const {
    if (node == nullptr) {
      return {file_id_, 0, 0};
    }
    auto* t = node->getSymbol();
    return {file_id_, static_cast<uint32_t>(t->getStartIndex()),
            static_cast<uint32_t>(t->getStopIndex() + 1)};
  }

  static std::string TextOf(antlr4::tree::TerminalNode* node) {
    return node == nullptr ? std::string() : node->getText();
  }

  std::optional<ast::Decl> BuildItem(P::ItemContext* item) {
    ast::Decl d;
    d.span = SpanOf(item);
    if (auto* v = item->versionDecl()) {
      d.kind = ast::DeclKind::Version;
      d.text = DecodeString(TextOf(v->STRING()));
      d.text_span = SpanOf(v->STRING());
    } else if (auto* im = item->importDecl()) {
      d.kind = ast::DeclKind::Import;
      d.annotations = BuildAnnotations(im->annotation());
      d.name = TextOf(im->ID());
      d.name_span = SpanOf(im->ID());
      d.text = DecodeString(TextOf(im->STRING()));
      d.text_span = SpanOf(im->STRING());
      d.has_import_args = im->LPAREN() != nullptr;
      for (auto* arg : im->importArg()) {
        d.import_args.push_back({TextOf(arg->ID()), SpanOf(arg), arg->expr() ? BuildExpr(arg->expr()) : nullptr});
      }
    } else if (auto* st = item->styleDecl()) {
      d.kind = ast::DeclKind::Style;
      d.name = TextOf(st->ID());
      d.name_span = SpanOf(st->ID());
    } else if (auto* a = item->attrDecl()) {
      d.kind = ast::DeclKind::Attr;
      d.annotations = BuildAnnotations(a->annotation());
      d.name = TextOf(a->ID());
      d.name_span = SpanOf(a->ID());
      d.value = BuildValue(a->valueExpr());
    } else if (auto* c = item->constDecl()) {
      d.kind = ast::DeclKind::Const;
      d.annotations = BuildAnnotations(c->annotation());
      d.name = TextOf(c->ID());
      d.name_span = SpanOf(c->ID());
      d.value = BuildValue(c->valueExpr());
    } else if (auto* f = item->functionDecl()) {
      d.kind = ast::DeclKind::Function;
      d.annotations = BuildAnnotations(f->annotation());
      d.name = TextOf(f->ID());
      d.name_span = SpanOf(f->ID());
      d.has_params = !f->getTokens(P::LPAREN).empty();
      d.params = BuildParams(f->params());
      d.locals = BuildLocals(f->withClause());
      d.value = BuildValue(f->valueExpr());
    } else if (auto* r = item->ruleDecl()) {
      d.kind = ast::DeclKind::Rule;
      d.annotations = BuildAnnotations(r->annotation());
      d.name = TextOf(r->ID());
      d.name_span = SpanOf(r->ID());
      d.has_params = r->params() != nullptr || !r->getTokens(P::LPAREN).empty();
      d.params = BuildParams(r->params());
      d.locals = BuildLocals(r->withClause());
      d.body = BuildBody(r->body());
    } else {
      return std::nullopt;
    }
    if (d.name.empty() && d.kind != ast::DeclKind::Version && d.kind != ast::DeclKind::Import) {
      // The parser reported the missing name; drop the poisoned declaration.
      return std::nullopt;
    }
    return d;
  }

  std::vector<ast::LocalVar> BuildLocals(P::WithClauseContext* ctx) {
    std::vector<ast::LocalVar> locals;
    if (ctx == nullptr) {
      return locals;
    }
    for (auto* v : ctx->localVar()) {
      if (v->paramName() == nullptr) continue;
      locals.push_back({v->paramName()->getText(), SpanOf(v->paramName()), BuildValue(v->valueExpr())});
    }
    return locals;
  }

  std::vector<ast::Param> BuildParams(P::ParamsContext* ctx) {
    std::vector<ast::Param> params;
    if (ctx == nullptr) {
      return params;
    }
    for (auto* id : ctx->paramName()) {
      params.push_back({id->getText(), SpanOf(id)});
    }
    return params;
  }

  std::vector<ast::Annotation> BuildAnnotations(const std::vector<P::AnnotationContext*>& list) {
    std::vector<ast::Annotation> out;
    for (auto* a : list) {
      ast::Annotation an;
      an.name = TextOf(a->ID());
      an.span = SpanOf(a);
      an.has_parens = !a->getTokens(P::LPAREN).empty();
      for (auto* arg : a->annotationArg()) {
        ast::AnnotationArg aa;
        aa.key = TextOf(arg->ID());
        aa.value = BuildExpr(arg->expr());
        aa.span = SpanOf(arg);
        an.args.push_back(std::move(aa));
      }
      out.push_back(std::move(an));
    }
    return out;
  }

  ast::BodyPtr BuildBody(P::BodyContext* ctx) {
    auto body = std::make_unique<ast::Body>();
    body->span = SpanOf(ctx);
    if (auto* c = dynamic_cast<P::CaseBodyContext*>(ctx)) {
      body->kind = ast::Body::Kind::Case;
      for (auto* br : c->caseBranch()) {
        body->branches.push_back({BuildExpr(br->expr()), BuildBody(br->body()), SpanOf(br)});
      }
      if (auto* e = c->elseBranch()) {
        body->otherwise = BuildBody(e->body());
      }
    } else if (auto* s = dynamic_cast<P::StochasticBodyContext*>(ctx)) {
      body->kind = ast::Body::Kind::Stochastic;
      for (auto* br : s->stochasticBranch()) {
        body->branches.push_back({BuildExpr(br->expr()), BuildBody(br->body()), SpanOf(br)});
      }
      if (auto* e = s->elseBranch()) {
        body->otherwise = BuildBody(e->body());
      }
    } else if (auto* q = dynamic_cast<P::SequenceBodyContext*>(ctx)) {
      body->kind = ast::Body::Kind::Sequence;
      if (q->sequence() != nullptr) {
        for (auto* el : q->sequence()->element()) {
          body->elements.push_back(BuildElement(el));
        }
      }
    }
    return body;
  }

  static std::string NameText(P::NameContext* n) {
    if (n == nullptr) {
      return {};
    }
    return n->ID() != nullptr ? n->ID()->getText() : TextOf(n->QID());
  }

  static std::string NameText(P::ValueNameContext* n) {
    if (n == nullptr) {
      return {};
    }
    return n->name() != nullptr ? NameText(n->name()) : n->getText();
  }

  ast::Element BuildElement(P::ElementContext* ctx) {
    ast::Element el;
    el.span = SpanOf(ctx);
    if (dynamic_cast<P::NilElementContext*>(ctx) != nullptr) {
      el.kind = ast::ElementKind::Nil;
      el.name = "NIL";
    } else if (auto* p = dynamic_cast<P::PushElementContext*>(ctx)) {
      el.kind = ast::ElementKind::Push;
      for (auto* c : p->element()) {
        el.children.push_back(BuildElement(c));
      }
    } else if (auto* b = dynamic_cast<P::BlockOperationContext*>(ctx)) {
      el.kind = ast::ElementKind::Call;
      el.name = NameText(b->name());
      el.name_span = SpanOf(b->name());
      el.has_parens = true;
      el.args = BuildArgs(b->arguments());
      el.has_block = true;
      if (b->parts() != nullptr) {
        el.parts = BuildParts(b->parts());
      }
      el.repeat = b->STAR() != nullptr;
    } else if (auto* c = dynamic_cast<P::CallElementContext*>(ctx)) {
      el.kind = ast::ElementKind::Call;
      el.name = NameText(c->name());
      el.name_span = SpanOf(c->name());
      el.has_parens = !c->getTokens(P::LPAREN).empty();
      el.args = BuildArgs(c->arguments());
      el.leaf = c->DOT() != nullptr;
    }
    return el;
  }

  std::vector<ast::Part> BuildParts(P::PartsContext* ctx) {
    std::vector<ast::Part> parts;
    for (auto* p : ctx->part()) {
      ast::Part part;
      part.span = SpanOf(p);
      if (auto* g = dynamic_cast<P::RepeatGroupPartContext*>(p)) {
        std::vector<ast::Part> group;
        if (g->parts() != nullptr) group = BuildParts(g->parts());
        if (g->STAR() == nullptr) {
          for (ast::Part& q : group) parts.push_back(std::move(q));
          continue;
        }
        part.kind = ast::Part::Kind::Group;
        part.group = std::move(group);
      } else if (auto* f = dynamic_cast<P::FloatingPartContext*>(p)) {
        part.size_kind = ast::SizeKind::Floating;
        part.key = BuildExpr(f->expr());
        part.body = BuildBody(f->body());
      } else if (auto* r = dynamic_cast<P::RelativePartContext*>(p)) {
        part.size_kind = ast::SizeKind::Relative;
        part.key = BuildExpr(r->expr());
        part.body = BuildBody(r->body());
      } else if (auto* pl = dynamic_cast<P::PlainPartContext*>(p)) {
        part.size_kind = ast::SizeKind::Absolute;
        part.key = BuildExpr(pl->expr());
        part.body = BuildBody(pl->body());
      } else if (auto* b = dynamic_cast<P::BarePartContext*>(p)) {
        part.body = std::make_unique<ast::Body>();
        part.body->span = SpanOf(b);
        for (auto* el : b->element()) part.body->elements.push_back(BuildElement(el));
      } else if (auto* m = dynamic_cast<P::MergedPartContext*>(p)) {
        part.size_kind = ast::SizeKind::Absolute;
        part.merged = true;
        part.key = BuildExpr(m->expr());
        part.body = BuildBody(m->body());
      } else {
        continue;
      }
      if (part.kind == ast::Part::Kind::Sized && part.body == nullptr) {
        part.body = std::make_unique<ast::Body>();
      }
      parts.push_back(std::move(part));
    }
    return parts;
  }

  std::vector<ast::Arg> BuildArgs(P::ArgumentsContext* ctx) {
    std::vector<ast::Arg> args;
    if (ctx == nullptr) {
      return args;
    }
    for (auto* a : ctx->argument()) {
      ast::Arg arg;
      arg.span = SpanOf(a);
      if (auto* r = dynamic_cast<P::RelativeArgumentContext*>(a)) {
        arg.relative = true;
        arg.value = BuildExpr(r->expr());
      } else if (auto* f = dynamic_cast<P::FloatingArgumentContext*>(a)) {
        arg.floating = true;
        arg.value = BuildExpr(f->expr());
      } else if (auto* p = dynamic_cast<P::PlainArgumentContext*>(a)) {
        arg.value = BuildValue(p->valueExpr());
      }
      if (arg.value == nullptr) {
        arg.value = Poison(arg.span);
      }
      args.push_back(std::move(arg));
    }
    return args;
  }

  ast::ExprPtr Poison(Span span) {
    auto e = std::make_unique<ast::Expr>();
    e->kind = ast::ExprKind::Error;
    e->span = span;
    return e;
  }

  static ast::Op OpOf(const std::string& s, bool unary) {
    if (unary) {
      return s == "-" ? ast::Op::Neg : s == "!" ? ast::Op::Not : ast::Op::Plus;
    }
    static const std::pair<const char*, ast::Op> kOps[] = {
        {"*", ast::Op::Mul}, {"/", ast::Op::Div}, {"%", ast::Op::Mod},  {"+", ast::Op::Add},
        {"-", ast::Op::Sub}, {"<", ast::Op::Lt},  {"<=", ast::Op::Le},  {">", ast::Op::Gt},
        {">=", ast::Op::Ge}, {"==", ast::Op::Eq}, {"!=", ast::Op::Ne},  {"&&", ast::Op::And},
        {"||", ast::Op::Or}};
    for (auto& [text, op] : kOps) {
      if (s == text) {
        return op;
      }
    }
    return ast::Op::None;
  }

  // `case a : x case b : y else : z` becomes a ? x : (b ? y : z).
  ast::ExprPtr BuildValue(P::ValueExprContext* ctx) {
    if (ctx == nullptr || ctx->exception != nullptr) {
      return Poison(SpanOf(ctx));
    }
    if (auto* p = dynamic_cast<P::PlainValueContext*>(ctx)) {
      if (p->chanceRest() == nullptr) {
        return BuildExpr(p->expr());
      }
      // The first percentage, then chanceRest's percentages; chanceRest's
      // values, the else value last.
      std::vector<P::ChanceOddsContext*> odds = p->chanceRest()->chanceOdds();
      std::vector<P::ValueExprContext*> values = p->chanceRest()->valueExpr();
      if (values.size() != odds.size() + 2) {
        return Poison(SpanOf(ctx));
      }
      auto e = std::make_unique<ast::Expr>();
      e->kind = ast::ExprKind::Chance;
      e->span = SpanOf(ctx);
      e->args.push_back(BuildExpr(p->expr()));
      e->args.push_back(BuildValue(values[0]));
      for (size_t i = 0; i < odds.size(); ++i) {
        e->args.push_back(BuildOdds(odds[i]));
        e->args.push_back(BuildValue(values[i + 1]));
      }
      e->args.push_back(BuildValue(values.back()));
      return e;
    }
    auto* c = dynamic_cast<P::CaseValueContext*>(ctx);
    if (c == nullptr) {
      return Poison(SpanOf(ctx));
    }
    // expr() holds the conditions, valueExpr() their values and the else value.
    std::vector<P::ExprContext*> conds = c->expr();
    std::vector<P::ValueExprContext*> values = c->valueExpr();
    if (conds.empty() || values.size() != conds.size() + 1) {
      return Poison(SpanOf(ctx));
    }
    ast::ExprPtr result = BuildValue(values.back());
    for (size_t j = conds.size(); j-- > 0;) {
      auto t = std::make_unique<ast::Expr>();
      t->kind = ast::ExprKind::Ternary;
      t->case_form = true;
      t->span = {file_id_, static_cast<uint32_t>(conds[j]->getStart()->getStartIndex()), result->span.end};
      t->args.push_back(BuildExpr(conds[j]));
      t->args.push_back(BuildValue(values[j]));
      t->args.push_back(std::move(result));
      result = std::move(t);
    }
    return result;
  }

  ast::ExprPtr BuildOdds(P::ChanceOddsContext* ctx) {
    if (ctx == nullptr || ctx->exception != nullptr) {
      return Poison(SpanOf(ctx));
    }
    if (ctx->expr() != nullptr) {
      auto inner = BuildExpr(ctx->expr());
      inner->parenthesized = true;
      return inner;
    }
    auto e = std::make_unique<ast::Expr>();
    e->span = SpanOf(ctx);
    if (ctx->NUMBER() != nullptr) {
      e->kind = ast::ExprKind::Number;
      e->text = TextOf(ctx->NUMBER());
      e->number = std::strtod(e->text.c_str(), nullptr);
    } else {
      e->kind = ast::ExprKind::Name;
      e->text = NameText(ctx->valueName());
      e->name_span = e->span;
    }
    return e;
  }

  ast::ExprPtr BuildExpr(P::ExprContext* ctx) {
    if (ctx == nullptr || ctx->exception != nullptr) {
      return Poison(SpanOf(ctx));
    }
    auto e = std::make_unique<ast::Expr>();
    e->span = SpanOf(ctx);
    if (auto* p = dynamic_cast<P::ParenExprContext*>(ctx)) {
      auto inner = BuildValue(p->valueExpr());
      inner->parenthesized = true;
      inner->span = e->span;
      return inner;
    }
    if (auto* cf = dynamic_cast<P::CompFunctionExprContext*>(ctx)) {
      e->kind = ast::ExprKind::CompFunction;
      e->text = NameText(cf->valueName());
      e->name_span = SpanOf(cf->valueName());
      for (auto* a : cf->valueExpr()) e->args.push_back(BuildValue(a));
      if (e->args.empty()) e->args.push_back(Poison(e->name_span));
      for (auto* part : cf->compValue()) {
        e->args.push_back(BuildExpr(part->expr()));
        e->args.push_back(BuildValue(part->valueExpr()));
        e->part_merged.push_back(part->getText().find(':') == std::string::npos ||
                                 part->getText().find('=') < part->getText().find(':'));
      }
      return e;
    }
    if (auto* c = dynamic_cast<P::CallExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Call;
      e->text = NameText(c->valueName());
      e->name_span = SpanOf(c->valueName());
      for (auto* a : c->valueExpr()) {
        e->args.push_back(BuildValue(a));
      }
    } else if (auto* ix = dynamic_cast<P::IndexExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Index;
      for (auto* a : ix->expr()) {
        e->args.push_back(BuildExpr(a));
      }
    } else if (auto* ar = dynamic_cast<P::ArrayExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Array;
      for (auto* row : ar->arrayRow()) {
        e->row_sizes.push_back(static_cast<uint32_t>(row->expr().size()));
        for (auto* a : row->expr()) {
          e->args.push_back(BuildExpr(a));
        }
      }
    } else if (auto* u = dynamic_cast<P::UnaryExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Unary;
      e->op = OpOf(u->op->getText(), true);
      e->args.push_back(BuildExpr(u->expr()));
    } else if (auto* b = dynamic_cast<P::BinaryExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Binary;
      e->op = OpOf(b->op->getText(), false);
      e->args.push_back(BuildExpr(b->expr(0)));
      e->args.push_back(BuildExpr(b->expr(1)));
    } else if (auto* t = dynamic_cast<P::TernaryExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Ternary;
      for (int i = 0; i < 3; ++i) {
        e->args.push_back(BuildExpr(t->expr(i)));
      }
    } else if (auto* n = dynamic_cast<P::NumberExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Number;
      e->text = TextOf(n->NUMBER());
      e->number = std::strtod(e->text.c_str(), nullptr);
      if (!std::isfinite(e->number)) {
        diags_.Emit(DiagKind::InvalidNumber, e->span, e->text.size() > 40 ? e->text.substr(0, 37) + "..." : e->text);
        e->kind = ast::ExprKind::Error;
      }
    } else if (auto* s = dynamic_cast<P::StringExprContext*>(ctx)) {
      e->kind = ast::ExprKind::String;
      e->text = DecodeString(TextOf(s->STRING()));
    } else if (auto* bo = dynamic_cast<P::BoolExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Bool;
      e->boolean = bo->TRUE() != nullptr;
    } else if (auto* nm = dynamic_cast<P::NameExprContext*>(ctx)) {
      e->kind = ast::ExprKind::Name;
      e->text = NameText(nm->valueName());
      e->name_span = e->span;
    }
    for (auto& a : e->args) {
      if (a == nullptr) {
        a = Poison(e->span);
      }
    }
    return e;
  }

  uint32_t file_id_;
  DiagnosticEngine& diags_;
};

}  // namespace

ast::File Parse(const SourceManager& sm, uint32_t file_id, DiagnosticEngine& diags,
                const ParseLimits& limits) {
  const SourceFile& file = sm.file(file_id);
  const std::string& text = file.text();
  ast::File empty;
  empty.file_id = file_id;

  size_t bad = FirstInvalidUtf8(text);
  if (bad != std::string::npos) {
    diags.Emit(DiagKind::InvalidUtf8, Span{file_id, static_cast<uint32_t>(bad), static_cast<uint32_t>(bad + 1)},
               fmt::format("0x{:02x}", static_cast<unsigned char>(text[bad])), bad);
    return empty;
  }
  auto [depth, where] = MaxNesting(text);
  if (depth > limits.max_nesting) {
    diags.Emit(DiagKind::NestingTooDeep, Span{file_id, static_cast<uint32_t>(where), static_cast<uint32_t>(where + 1)},
               limits.max_nesting);
    return empty;
  }

  antlr4::ANTLRInputStream input;
  try {
    input.load(text);
  } catch (const std::exception&) {
    // The check above should have caught it; ANTLR's converter is the judge.
    diags.Emit(DiagKind::InvalidUtf8, Span{file_id, 0, 1}, "?", 0);
    return empty;
  }
  splitgramLexer lexer(&input);
  lexer.removeErrorListeners();

  // ANTLR indexes code points; spans are byte offsets. Outside ASCII every
  // token is given its byte offsets (and its text, which ANTLR would otherwise
  // fetch by index).
  std::vector<uint32_t> byte_of;
  if (std::any_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x80; })) {
    for (uint32_t i = 0; i < text.size(); ++i) {
      if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) byte_of.push_back(i);
    }
    byte_of.push_back(static_cast<uint32_t>(text.size()));
  }
  auto to_bytes = [&](std::unique_ptr<antlr4::Token>& tok) {
    if (byte_of.empty() || tok->getType() == antlr4::Token::EOF) return;
    auto fixed = std::make_unique<antlr4::CommonToken>(tok.get());
    fixed->setText(tok->getText());
    size_t start = std::min(tok->getStartIndex(), byte_of.size() - 1);
    size_t stop_next = std::min(tok->getStopIndex() + 1, byte_of.size() - 1);
    fixed->setStartIndex(byte_of[start]);
    fixed->setStopIndex(byte_of[stop_next] - 1);
    tok = std::move(fixed);
  };

  // Lexical problems are reported here and the offending tokens repaired or
  // dropped, so the parser reports only grammar errors.
  std::vector<std::unique_ptr<antlr4::Token>> tokens;
  std::vector<ast::Comment> comments;
  for (;;) {
    std::unique_ptr<antlr4::Token> tok = lexer.nextToken();
    to_bytes(tok);
    size_t type = tok->getType();
    Span span{file_id, static_cast<uint32_t>(tok->getStartIndex()),
              static_cast<uint32_t>(tok->getStopIndex() + 1)};
    if (type == splitgramLexer::ERROR_CHAR) {
      diags.Emit(DiagKind::InvalidCharacter, span, tok->getText());
      continue;
    }
    if (type == splitgramLexer::UNTERMINATED_STRING) {
      diags.Emit(DiagKind::UnterminatedString, span);
      auto fixed = std::make_unique<antlr4::CommonToken>(tok.get());
      fixed->setType(splitgramLexer::STRING);
      tok = std::move(fixed);
    } else if (type == splitgramLexer::BLOCK_COMMENT || type == splitgramLexer::LINE_COMMENT ||
               type == splitgramLexer::HASH_COMMENT) {
      std::string t = tok->getText();
      if (type == splitgramLexer::BLOCK_COMMENT && (t.size() < 4 || t.compare(t.size() - 2, 2, "*/") != 0)) {
        diags.Emit(DiagKind::UnterminatedComment, Span{file_id, span.begin, span.begin + 2});
      }
      comments.push_back({span, std::move(t)});
    }
    bool eof = type == antlr4::Token::EOF;
    tokens.push_back(std::move(tok));
    if (eof) {
      break;
    }
  }

  antlr4::ListTokenSource source(std::move(tokens));
  antlr4::CommonTokenStream stream(&source);
  splitgramParser parser(&stream);
  parser.removeErrorListeners();
  DiagListener listener(file, file_id, diags);
  parser.addErrorListener(&listener);

  P::FileContext* tree = parser.file();
  // Later phases walk expressions recursively; a chain like 1 + 1 + ... with
  // 100 000 terms is as deep as 100 000 brackets, so the depth is bounded here.
  // Each declaration is measured alone; one that is too deep is reported at
  // its start and left out, and the others are kept.
  std::vector<P::ItemContext*> too_deep;
  for (P::ItemContext* item : tree->item()) {
    if (DeepestNode(item) > limits.max_tree_depth) {
      uint32_t at = static_cast<uint32_t>(item->getStart()->getStartIndex());
      diags.Emit(DiagKind::NestingTooDeep, Span{file_id, at, at + 1}, limits.max_tree_depth);
      too_deep.push_back(item);
    }
  }
  Builder builder(file_id, diags);
  ast::File result = builder.BuildFile(tree, too_deep);
  result.comments = std::move(comments);
  return result;
}

}  // namespace sg

#include "driver/lsp/server.h"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "compiler/ast/ast_print.h"
#include "compiler/check/check.h"
#include "compiler/ir/ir.h"
#include "compiler/parse/parse.h"
#include "driver/lsp/symbols.h"

namespace sg::lsp {

namespace {

using json = nlohmann::json;

// LSP's SymbolKind and CompletionItemKind numbers.
constexpr int kSymClass = 5, kSymFunction = 12, kSymVariable = 13, kSymConstant = 14;
constexpr int kItemFunction = 3, kItemVariable = 6, kItemClass = 7, kItemProperty = 10, kItemConstant = 21;

namespace fs = std::filesystem;

std::string PathOf(const std::string& uri) {
  return uri.rfind("file://", 0) == 0 ? uri.substr(7) : uri;
}

// LSP counts columns in UTF-16 code units; splitgram's spans count bytes.
uint32_t Utf16Units(std::string_view text) {
  uint32_t units = 0;
  for (unsigned char c : text) {
    if ((c & 0xC0) != 0x80) units += c >= 0xF0 ? 2 : 1;
  }
  return units;
}

// The byte in `line` where `units` UTF-16 code units end (the line's end at most).
uint32_t ByteOfUnits(std::string_view line, uint32_t units) {
  uint32_t seen = 0;
  for (uint32_t i = 0; i < line.size(); ++i) {
    auto c = static_cast<unsigned char>(line[i]);
    if ((c & 0xC0) == 0x80) continue;
    if (seen >= units) return i;
    seen += c >= 0xF0 ? 2 : 1;
  }
  return static_cast<uint32_t>(line.size());
}

// A stdlib module as a file an editor can open (definitions inside it): written
// once under the user's cache directory.
std::string StdlibUri(const std::string& name, const std::string& text) {
  const char* cache = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  fs::path dir = cache && *cache ? fs::path(cache) : fs::path(home && *home ? home : "/tmp") / ".cache";
  dir /= "splitgram/std";
  fs::path file = dir / (name + ".sg");
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::ifstream old(file, std::ios::binary);
  std::string current((std::istreambuf_iterator<char>(old)), std::istreambuf_iterator<char>());
  if (current != text) {
    fs::path tmp = dir / (name + ".sg.tmp");
    std::ofstream(tmp, std::ios::binary) << text;
    fs::rename(tmp, file, ec);
  }
  return "file://" + file.string();
}

// One open document: its last compilation (its text and parse are the main
// file, file 0; the imports answer for names defined in other files) and its
// symbol occurrences.
struct Document {
  std::string uri;
  Compilation compilation;
  std::vector<Occurrence> occurrences;
  const SourceFile& source() const { return compilation.sources.file(0); }
  const ast::File& file() const { return compilation.files[0]; }
};

// A declaration in an imported file.
struct Imported {
  const ast::Decl* decl = nullptr;
  const SourceFile* source = nullptr;
};

class Server {
 public:
  Server(std::istream& in, std::ostream& out) : in_(in), out_(out) {}

  int Run() {
    for (;;) {
      std::optional<json> msg = Read();
      if (!msg) return shutdown_ ? 0 : 1;
      std::string method = msg->value("method", "");
      if (method == "exit") return shutdown_ ? 0 : 1;
      json id = msg->contains("id") ? (*msg)["id"] : json();
      json params = msg->value("params", json::object());
      try {
        Handle(method, id, params);
      } catch (const std::exception& e) {
        if (!id.is_null()) Error(id, -32603, std::string("internal error: ") + e.what());
      }
    }
  }

 private:
  // ---- Transport ----------------------------------------------------------------

  std::optional<json> Read() {
    size_t length = 0;
    std::string line;
    while (std::getline(in_, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) break;
      if (line.rfind("Content-Length:", 0) == 0) length = std::stoul(line.substr(15));
    }
    if (!in_ || length == 0 || length > (256u << 20)) return std::nullopt;
    std::string body(length, '\0');
    in_.read(body.data(), static_cast<std::streamsize>(length));
    if (!in_) return std::nullopt;
    json j = json::parse(body, nullptr, false);
    if (j.is_discarded()) return json::object();
    return j;
  }

  void Send(const json& j) {
    std::string body = j.dump(-1, ' ', false, json::error_handler_t::replace);
    out_ << "Content-Length: " << body.size() << "\r\n\r\n" << body << std::flush;
  }
  void Reply(const json& id, const json& result) { Send({{"jsonrpc", "2.0"}, {"id", id}, {"result", result}}); }
  void Error(const json& id, int code, const std::string& message) {
    Send({{"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", code}, {"message", message}}}});
  }

  // ---- Positions ------------------------------------------------------------------

  static json Position(const SourceFile& f, uint32_t offset) {
    LineCol lc = f.Locate(offset);
    std::string_view line = f.Line(lc.line);
    uint32_t col = std::min<uint32_t>(lc.col - 1, static_cast<uint32_t>(line.size()));
    return {{"line", lc.line - 1}, {"character", Utf16Units(line.substr(0, col))}};
  }
  static json Range(const SourceFile& f, Span s) { return {{"start", Position(f, s.begin)}, {"end", Position(f, s.end)}}; }
  json Range(const Document& d, Span s) const { return Range(d.source(), s); }
  uint32_t Offset(const Document& d, const json& pos) const {
    const SourceFile& f = d.source();
    uint32_t line = pos.value("line", 0u) + 1;
    uint32_t col = line <= f.line_count() ? ByteOfUnits(f.Line(line), pos.value("character", 0u)) : 0;
    return f.OffsetOf({line, col + 1});
  }
  json Location(const Document& d, Span s) const { return {{"uri", d.uri}, {"range", Range(d, s)}}; }
  static json Location(const Imported& i) {
    const std::string& path = i.source->path();
    std::string uri = path.rfind("std:", 0) == 0 ? StdlibUri(path.substr(4), i.source->text())
                                                 : "file://" + fs::absolute(path).lexically_normal().string();
    return {{"uri", uri}, {"range", Range(*i.source, i.decl->name_span)}};
  }

  // ---- Documents --------------------------------------------------------------------

  // Compiles the text (parse, imports, check) and publishes its diagnostics.
  void Open(const std::string& uri, const std::string& text) {
    Document& d = docs_[uri];
    d.uri = uri;
    DiagnosticEngine diags;
    d.compilation = CompileText(PathOf(uri), text, diags);
    d.occurrences = CollectOccurrences(d.file());
    json list = json::array();
    for (const Diagnostic& diag : diags.diagnostics()) {
      if (diag.span.valid() && diag.span.file != 0) continue;
      Span s = diag.span.valid() ? diag.span : Span{0, 0, 0};
      if (s.end <= s.begin) s.end = s.begin + 1;
      list.push_back({{"range", Range(d, s)},
                      {"severity", diag.severity == Severity::Error ? 1 : 2},
                      {"code", std::string(InfoOf(diag.kind).code)},
                      {"source", "splitgram"},
                      {"message", diag.message}});
    }
    Send({{"jsonrpc", "2.0"},
          {"method", "textDocument/publishDiagnostics"},
          {"params", {{"uri", d.uri}, {"diagnostics", list}}}});
  }

  Document* Doc(const json& params) {
    auto it = docs_.find(params["textDocument"].value("uri", ""));
    return it == docs_.end() ? nullptr : &it->second;
  }

  // ---- Symbols ------------------------------------------------------------------------

  const Occurrence* At(const Document& d, const json& pos) const {
    uint32_t off = Offset(d, pos);
    for (const Occurrence& o : d.occurrences) {
      if (off >= o.span.begin && off < o.span.end) return &o;
    }
    return nullptr;
  }

  static bool SameSymbol(const Occurrence& a, const Occurrence& b) {
    if (a.name != b.name) return false;
    auto group = [](SymbolKind k) {
      return k == SymbolKind::Attr || k == SymbolKind::Const ? SymbolKind::Attr : k;
    };
    if (group(a.kind) != group(b.kind)) return false;
    return a.kind != SymbolKind::Param || a.decl == b.decl;
  }

  const Occurrence* Definition(const Document& d, const Occurrence& o) const {
    for (const Occurrence& x : d.occurrences) {
      if (x.definition && SameSymbol(x, o)) return &x;
    }
    return nullptr;
  }

  // The file a document's import declaration loaded, in its compilation.
  static const ast::File* ImportedFile(const Compilation& c, const ast::File& from, const ast::Decl& imp) {
    auto it = c.import_files.find({from.file_id, imp.text});
    uint32_t id = it == c.import_files.end() ? Span::kNoFile : it->second;
    for (const ast::File& f : c.files) {
      if (f.file_id == id && id != Span::kNoFile) return &f;
    }
    return nullptr;
  }

  static bool KindFits(const ast::Decl& decl, SymbolKind kind) {
    switch (kind) {
      case SymbolKind::Rule:
        return decl.kind == ast::DeclKind::Rule;
      case SymbolKind::Function:
        return decl.kind == ast::DeclKind::Function;
      case SymbolKind::Attr:
      case SymbolKind::Const:
        return decl.kind == ast::DeclKind::Attr || decl.kind == ast::DeclKind::Const;
      default:
        return false;
    }
  }

  // Finds `name` declared in `file` or, unqualified, in files it merges
  // (`import "x.sg"`); `alias.name` in the file imported as alias.
  static std::optional<Imported> FindIn(const Compilation& c, const ast::File& file, const std::string& name,
                                        SymbolKind kind, int depth, bool self) {
    if (depth > 16) return std::nullopt;
    size_t dot = name.find('.');
    for (const ast::Decl& decl : file.decls) {
      if (self && dot == std::string::npos && decl.name == name && KindFits(decl, kind)) {
        return Imported{&decl, &c.sources.file(file.file_id)};
      }
    }
    for (const ast::Decl& decl : file.decls) {
      if (decl.kind != ast::DeclKind::Import) continue;
      bool into = dot != std::string::npos ? decl.name == name.substr(0, dot) : decl.name.empty();
      if (!into) continue;
      const ast::File* next = ImportedFile(c, file, decl);
      if (next == nullptr) continue;
      if (auto r = FindIn(c, *next, dot != std::string::npos ? name.substr(dot + 1) : name, kind, depth + 1, true)) {
        return r;
      }
    }
    return std::nullopt;
  }

  std::optional<Imported> ImportedDefinition(const Document& d, const Occurrence& o) const {
    return FindIn(d.compilation, d.file(), o.name, o.kind, 0, false);
  }

  const ast::Decl* DeclOf(const Document& d, const Occurrence& def) const {
    return def.decl >= 0 && def.decl < static_cast<int>(d.file().decls.size()) ? &d.file().decls[def.decl] : nullptr;
  }

  std::string HoverText(const Document& d, const Occurrence& o) const {
    switch (o.kind) {
      case SymbolKind::Operation:
        if (auto op = ir::FindOperation(o.name)) return fmt::format("**operation** `{}`\n\n{}", o.name, ir::InfoOf(*op).doc);
        break;
      case SymbolKind::Builtin:
        if (auto b = ir::FindBuiltin(o.name)) return fmt::format("**built-in** `{}`", ir::InfoOf(*b).doc);
        break;
      case SymbolKind::ShapeAttr:
        return fmt::format("**shape attribute** `{}`", o.name);
      default:
        break;
    }
    const Occurrence* def = Definition(d, o);
    if (def == nullptr) {
      if (auto imp = ImportedDefinition(d, o)) {
        const SourceFile& src = *imp->source;
        std::string where = fmt::format("{}, line {}", fs::path(src.path()).filename().string(),
                                        src.Locate(imp->decl->name_span.begin).line);
        return DeclHover(*imp->decl, o.name, where);
      }
      return o.kind == SymbolKind::Rule ? fmt::format("`{}`: a leaf (no rule of this name)", o.name)
                                        : fmt::format("`{}`: not defined in this file or its imports", o.name);
    }
    const ast::Decl* decl = DeclOf(d, *def);
    LineCol lc = d.source().Locate(def->span.begin);
    if (def->kind == SymbolKind::Param) {
      if (decl) {
        for (const ast::LocalVar& v : decl->locals) {
          if (v.name == o.name) {
            return fmt::format("**local variable** `{}` of `{}`\n```\n{} := {}\n```", o.name, decl->name, o.name,
                               ast::PrintValue(*v.value));
          }
        }
      }
      return fmt::format("**parameter** `{}` of `{}`", o.name, decl ? decl->name : "?");
    }
    if (decl == nullptr) return fmt::format("`{}`", o.name);
    return DeclHover(*decl, o.name, fmt::format("line {}", lc.line));
  }

  // A rule's signature, a function's or attr's value with its documentation.
  static std::string DeclHover(const ast::Decl& decl, const std::string& name, const std::string& where) {
    std::string params;
    if (decl.has_params) {
      for (size_t i = 0; i < decl.params.size(); ++i) params += (i ? ", " : "") + decl.params[i].name;
      params = "(" + params + ")";
    }
    std::string value = decl.value ? ast::PrintValue(*decl.value) : "";
    std::string text;
    if (decl.kind == ast::DeclKind::Rule) {
      text = fmt::format("```\n{}{} -->\n```\nrule, {}", name, params, where);
    } else if (decl.kind == ast::DeclKind::Function) {
      text = fmt::format("```\n{}{} = {}\n```\nfunction, {}", name, params, value, where);
    } else {
      text = fmt::format("```\n{} {} = {}\n```", decl.kind == ast::DeclKind::Const ? "const" : "attr", name, value);
    }
    for (const ast::Annotation& a : decl.annotations) {
      if (a.name == "Description" && !a.args.empty() && a.args[0].value->kind == ast::ExprKind::String) {
        text += "\n\n" + a.args[0].value->text;
      } else if (a.name == "Range") {
        std::string r;
        for (const ast::AnnotationArg& arg : a.args) {
          r += (r.empty() ? "" : ", ") + (arg.key.empty() ? "" : arg.key + " = ") + ast::PrintExpr(*arg.value);
        }
        text += "\n\nrange: " + r;
      }
    }
    if (decl.kind == ast::DeclKind::Attr || decl.kind == ast::DeclKind::Const) text += "\n\n" + where;
    return text;
  }

  // ---- Requests -----------------------------------------------------------------------

  void Handle(const std::string& method, const json& id, const json& params) {
    if (method == "initialize") {
      Reply(id, {{"capabilities",
                  {{"textDocumentSync", 1},
                   {"hoverProvider", true},
                   {"definitionProvider", true},
                   {"referencesProvider", true},
                   {"renameProvider", true},
                   {"documentSymbolProvider", true},
                   {"documentFormattingProvider", true},
                   {"completionProvider", {{"triggerCharacters", json::array({"."})}}}}},
                 {"serverInfo", {{"name", "splitgram"}}}});
    } else if (method == "shutdown") {
      shutdown_ = true;
      Reply(id, nullptr);
    } else if (method == "textDocument/didOpen") {
      Open(params["textDocument"]["uri"], params["textDocument"]["text"]);
    } else if (method == "textDocument/didChange") {
      const json& changes = params["contentChanges"];
      if (!changes.empty()) Open(params["textDocument"]["uri"], changes.back()["text"]);
    } else if (method == "textDocument/didClose") {
      docs_.erase(params["textDocument"].value("uri", ""));
    } else if (!id.is_null()) {
      Request(method, id, params);
    }
  }

  void Request(const std::string& method, const json& id, const json& params) {
    Document* d = params.contains("textDocument") ? Doc(params) : nullptr;
    if (d == nullptr) {
      Error(id, -32602, "unknown document");
      return;
    }
    const Occurrence* o = params.contains("position") ? At(*d, params["position"]) : nullptr;
    if (method == "textDocument/hover") {
      Reply(id, o ? json{{"contents", {{"kind", "markdown"}, {"value", HoverText(*d, *o)}}}, {"range", Range(*d, o->span)}}
                  : json(nullptr));
    } else if (method == "textDocument/definition") {
      const Occurrence* def = o ? Definition(*d, *o) : nullptr;
      std::optional<Imported> imp = o && !def ? ImportedDefinition(*d, *o) : std::nullopt;
      Reply(id, def ? Location(*d, def->span) : imp ? Location(*imp) : json(nullptr));
    } else if (method == "textDocument/references") {
      json list = json::array();
      bool with_decl = params.value("context", json::object()).value("includeDeclaration", true);
      if (o) {
        for (const Occurrence& x : d->occurrences) {
          if (SameSymbol(x, *o) && (with_decl || !x.definition)) list.push_back(Location(*d, x.span));
        }
      }
      Reply(id, list);
    } else if (method == "textDocument/rename") {
      Rename(*d, o, id, params.value("newName", ""));
    } else if (method == "textDocument/documentSymbol") {
      json list = json::array();
      for (const ast::Decl& decl : d->file().decls) {
        int kind = decl.kind == ast::DeclKind::Rule       ? kSymClass
                   : decl.kind == ast::DeclKind::Function ? kSymFunction
                   : decl.kind == ast::DeclKind::Const    ? kSymConstant
                   : decl.kind == ast::DeclKind::Attr     ? kSymVariable
                                                          : 0;
        if (kind == 0) continue;
        list.push_back({{"name", decl.name},
                        {"kind", kind},
                        {"range", Range(*d, decl.span)},
                        {"selectionRange", Range(*d, decl.name_span)}});
      }
      Reply(id, list);
    } else if (method == "textDocument/completion") {
      Reply(id, Completions(*d));
    } else if (method == "textDocument/formatting") {
      DiagnosticEngine diags;
      ast::File f = Parse(d->compilation.sources, 0, diags);
      if (diags.has_errors()) {
        Reply(id, nullptr);
        return;
      }
      const std::string& text = d->source().text();
      Reply(id, json::array({{{"range", Range(*d, Span{0, 0, static_cast<uint32_t>(text.size())})},
                              {"newText", ast::Print(f, d->source())}}}));
    } else {
      Error(id, -32601, "method not found: " + method);
    }
  }

  void Rename(const Document& d, const Occurrence* o, const json& id, const std::string& name) {
    bool ident = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') &&
                 std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    if (o == nullptr || !ident || Definition(d, *o) == nullptr) {
      Error(id, -32602, o == nullptr ? "nothing to rename here" : !ident ? "`" + name + "` is not a name" : "only names defined in this file can be renamed");
      return;
    }
    json edits = json::array();
    for (const Occurrence& x : d.occurrences) {
      if (SameSymbol(x, *o)) edits.push_back({{"range", Range(d, x.span)}, {"newText", name}});
    }
    Reply(id, {{"changes", {{d.uri, edits}}}});
  }

  json Completions(const Document& d) const {
    json items = json::array();
    auto add = [&](const std::string& label, int kind, const std::string& detail) {
      items.push_back({{"label", label}, {"kind", kind}, {"detail", detail}});
    };
    for (int i = 0; i < ir::kOperationCount; ++i) {
      const ir::OpInfo& op = ir::InfoOf(static_cast<ir::OpKind>(i));
      add(op.name, kItemFunction, op.doc);
    }
    for (int i = 0; i < ir::kBuiltinCount; ++i) {
      const ir::BuiltinInfo& b = ir::InfoOf(static_cast<ir::BuiltinKind>(i));
      add(b.name, kItemFunction, b.doc);
    }
    for (int i = 0; i <= static_cast<int>(ir::ShapeAttrKind::LotIndex); ++i) {
      add(ir::NameOf(static_cast<ir::ShapeAttrKind>(i)), kItemProperty, "shape attribute");
    }
    auto add_decls = [&](const ast::File& file, const std::string& prefix, const std::string& from) {
      for (const ast::Decl& decl : file.decls) {
        std::string label = prefix + decl.name;
        if (decl.kind == ast::DeclKind::Rule) add(label, kItemClass, "rule" + from);
        if (decl.kind == ast::DeclKind::Attr) add(label, kItemVariable, "attr" + from);
        if (decl.kind == ast::DeclKind::Const) add(label, kItemConstant, "const" + from);
        if (decl.kind == ast::DeclKind::Function) add(label, kItemFunction, "function" + from);
      }
    };
    add_decls(d.file(), "", "");
    // Names the file's imports bring: `alias.Name`, or `Name` from a merged import.
    for (const ast::Decl& imp : d.file().decls) {
      if (imp.kind != ast::DeclKind::Import) continue;
      if (const ast::File* f = ImportedFile(d.compilation, d.file(), imp)) {
        add_decls(*f, imp.name.empty() ? "" : imp.name + ".", " from " + imp.text);
      }
    }
    return items;
  }

  std::istream& in_;
  std::ostream& out_;
  std::map<std::string, Document> docs_;
  bool shutdown_ = false;
};

}  // namespace

int RunServer(std::istream& in, std::ostream& out) { return Server(in, out).Run(); }

}  // namespace sg::lsp

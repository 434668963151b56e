// Scripted language-server sessions: JSON-RPC messages in, messages out.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "compiler/ir/ir.h"
#include "driver/lsp/server.h"

namespace sg::lsp {
namespace {

using json = nlohmann::json;

const char* kUri = "file:///tmp/house.sg";
const char* kText =
    "@Description(\"Height of the walls\")\n"
    "@Range(min=3, max=12)\n"
    "attr height = 6\n"
    "\n"
    "Lot --> extrude(height) Mass\n"
    "\n"
    "Mass --> comp(f) { top : Roof. | side : Facade }\n"
    "\n"
    "Facade --> split(y) { ~3 : Floor }*\n"
    "\n"
    "Floor --> split(x) { ~2 : Mass }*\n";

std::string Frame(const json& j) {
  std::string body = j.dump();
  return "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

json Request(int id, const std::string& method, json params) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}};
}

json Notify(const std::string& method, json params) {
  return {{"jsonrpc", "2.0"}, {"method", method}, {"params", params}};
}

json At(int line, int character) {
  return {{"textDocument", {{"uri", kUri}}}, {"position", {{"line", line}, {"character", character}}}};
}

struct Session {
  std::vector<json> out;
  int code = -1;

  const json& Reply(int id) const {
    for (const json& m : out) {
      if (m.contains("id") && m["id"] == id) return m;
    }
    static const json kNone;
    ADD_FAILURE() << "no reply to request " << id;
    return kNone;
  }
  std::vector<json> Notifications(const std::string& method) const {
    std::vector<json> list;
    for (const json& m : out) {
      if (m.value("method", "") == method) list.push_back(m);
    }
    return list;
  }
};

Session RunSession(const std::vector<json>& messages) {
  std::string input;
  for (const json& m : messages) input += Frame(m);
  std::istringstream in(input);
  std::ostringstream out;
  Session s;
  s.code = RunServer(in, out);
  std::string text = out.str();
  size_t pos = 0;
  while ((pos = text.find("Content-Length: ", pos)) != std::string::npos) {
    size_t len = std::stoul(text.substr(pos + 16));
    size_t body = text.find("\r\n\r\n", pos) + 4;
    s.out.push_back(json::parse(text.substr(body, len)));
    pos = body + len;
  }
  return s;
}

std::vector<json> Opened(const std::string& text, const std::string& uri = kUri) {
  return {Request(1, "initialize", {{"capabilities", json::object()}}), Notify("initialized", json::object()),
          Notify("textDocument/didOpen", {{"textDocument", {{"uri", uri}, {"languageId", "splitgram"}, {"version", 1},
                                                            {"text", text}}}})};
}

json AtUri(const std::string& uri, int line, int character) {
  return {{"textDocument", {{"uri", uri}}}, {"position", {{"line", line}, {"character", character}}}};
}

TEST(Lsp, InitializeAdvertisesTheFeatures) {
  std::vector<json> m = Opened(kText);
  m.push_back(Request(99, "shutdown", nullptr));
  m.push_back(Notify("exit", nullptr));
  Session s = RunSession(m);
  EXPECT_EQ(s.code, 0);
  const json& caps = s.Reply(1)["result"]["capabilities"];
  for (const char* c : {"hoverProvider", "definitionProvider", "referencesProvider", "renameProvider",
                        "documentSymbolProvider", "documentFormattingProvider", "completionProvider"}) {
    EXPECT_TRUE(caps.contains(c)) << c;
  }
}

TEST(Lsp, DiagnosticsAsYouType) {
  std::vector<json> m = Opened(kText);
  m.push_back(Notify("textDocument/didChange",
                     {{"textDocument", {{"uri", kUri}, {"version", 2}}},
                      {"contentChanges", json::array({{{"text", "attr height = 6\nLot --> extrude(hieght) Mass.\n"}}})}}));
  Session s = RunSession(m);
  std::vector<json> pubs = s.Notifications("textDocument/publishDiagnostics");
  ASSERT_EQ(pubs.size(), 2u);
  EXPECT_TRUE(pubs[0]["params"]["diagnostics"].empty()) << pubs[0].dump();
  const json& d = pubs[1]["params"]["diagnostics"][0];
  EXPECT_EQ(d["code"], "E0203");
  EXPECT_EQ(d["range"]["start"]["line"], 1);
  EXPECT_EQ(d["range"]["start"]["character"], 16);
  EXPECT_NE(d["message"].get<std::string>().find("did you mean `height`"), std::string::npos) << d.dump();
}

TEST(Lsp, HoverShowsAttrsWithRangeAndOperations) {
  std::vector<json> m = Opened(kText);
  m.push_back(Request(2, "textDocument/hover", At(4, 18)));  // height in extrude(height)
  m.push_back(Request(3, "textDocument/hover", At(4, 10)));  // extrude
  m.push_back(Request(4, "textDocument/hover", At(6, 40)));  // Facade
  Session s = RunSession(m);
  std::string attr = s.Reply(2)["result"]["contents"]["value"];
  EXPECT_NE(attr.find("attr height = 6"), std::string::npos) << attr;
  EXPECT_NE(attr.find("Height of the walls"), std::string::npos) << attr;
  EXPECT_NE(attr.find("range: min = 3, max = 12"), std::string::npos) << attr;
  std::string op = s.Reply(3)["result"]["contents"]["value"];
  EXPECT_NE(op.find("extrude([direction,] h)"), std::string::npos) << op;
  std::string rule = s.Reply(4)["result"]["contents"]["value"];
  EXPECT_NE(rule.find("Facade -->"), std::string::npos) << rule;
  EXPECT_NE(rule.find("line 9"), std::string::npos) << rule;
}

TEST(Lsp, DefinitionAndReferences) {
  std::vector<json> m = Opened(kText);
  m.push_back(Request(2, "textDocument/definition", At(10, 27)));  // Mass in Floor's body
  json refs = At(6, 1);                                             // Mass's definition
  refs["context"] = {{"includeDeclaration", true}};
  m.push_back(Request(3, "textDocument/references", refs));
  Session s = RunSession(m);
  const json& def = s.Reply(2)["result"];
  EXPECT_EQ(def["uri"], kUri);
  EXPECT_EQ(def["range"]["start"]["line"], 6);
  EXPECT_EQ(def["range"]["start"]["character"], 0);
  const json& list = s.Reply(3)["result"];
  ASSERT_EQ(list.size(), 3u) << list.dump();
  EXPECT_EQ(list[0]["range"]["start"]["line"], 4);
  EXPECT_EQ(list[1]["range"]["start"]["line"], 6);
  EXPECT_EQ(list[2]["range"]["start"]["line"], 10);
}

TEST(Lsp, RenameEditsEveryUse) {
  std::vector<json> m = Opened(kText);
  json p = At(2, 6);  // attr height
  p["newName"] = "wall_height";
  m.push_back(Request(2, "textDocument/rename", p));
  json bad = At(2, 6);
  bad["newName"] = "2bad";
  m.push_back(Request(3, "textDocument/rename", bad));
  Session s = RunSession(m);
  const json& edits = s.Reply(2)["result"]["changes"][kUri];
  ASSERT_EQ(edits.size(), 2u) << edits.dump();
  EXPECT_EQ(edits[0]["newText"], "wall_height");
  EXPECT_EQ(edits[1]["range"]["start"]["line"], 4);
  EXPECT_EQ(edits[1]["range"]["start"]["character"], 16);
  EXPECT_TRUE(s.Reply(3).contains("error"));
}

TEST(Lsp, SymbolsCompletionAndFormatting) {
  std::vector<json> m = Opened("attr  h=3\nLot-->extrude( h )Mass.  // tall\n");
  m.push_back(Request(2, "textDocument/documentSymbol", {{"textDocument", {{"uri", kUri}}}}));
  m.push_back(Request(3, "textDocument/completion", At(1, 8)));
  m.push_back(Request(4, "textDocument/formatting", {{"textDocument", {{"uri", kUri}}}, {"options", json::object()}}));
  Session s = RunSession(m);
  const json& syms = s.Reply(2)["result"];
  ASSERT_EQ(syms.size(), 2u);
  EXPECT_EQ(syms[0]["name"], "h");
  EXPECT_EQ(syms[1]["name"], "Lot");
  std::set<std::string> labels;
  for (const json& item : s.Reply(3)["result"]) labels.insert(item["label"]);
  for (const char* want : {"split", "comp", "roofHip", "scope.sx", "rand", "Lot", "h"}) {
    EXPECT_TRUE(labels.count(want)) << want;
  }
  const json& edit = s.Reply(4)["result"][0];
  EXPECT_EQ(edit["newText"], "attr h = 3\nLot --> extrude(h) Mass.  // tall\n");
}

// Columns are UTF-16 code units, as LSP counts them: "é" is one unit (two
// bytes), the emoji two units (four bytes).
TEST(Lsp, PositionsCountUtf16CodeUnits) {
  std::string text = "Lot --> print(\"\xc3\xa9\xf0\x9f\x8f\xa0\") Mass\nMass --> extrude(hieght) X.\n";
  std::vector<json> m = Opened("attr height = 3\n" + text);
  m.push_back(Request(2, "textDocument/definition", At(1, 21)));  // Mass after the string
  m.push_back(Request(3, "textDocument/hover", At(1, 21)));
  Session s = RunSession(m);
  const json& def = s.Reply(2)["result"];
  EXPECT_EQ(def["range"]["start"]["line"], 2) << def.dump();
  const json& hover = s.Reply(3)["result"];
  EXPECT_EQ(hover["range"]["start"]["character"], 21) << hover.dump();
  EXPECT_EQ(hover["range"]["end"]["character"], 25) << hover.dump();
  std::vector<json> pubs = s.Notifications("textDocument/publishDiagnostics");
  ASSERT_EQ(pubs.size(), 1u);
  EXPECT_EQ(pubs[0]["params"]["diagnostics"][0]["range"]["start"]["character"], 17);
}

// Names from imports: hover shows their documentation, definition goes to the
// imported file (a stdlib module as a cached copy), completion offers them.
TEST(Lsp, ImportedNamesHaveHoverDefinitionAndCompletion) {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("sg_lsp_imports_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "parts.sg") << "@Description(\"A window with a sill\")\nWindow(w) --> s(w, '1, '1) Glass.\n"
                                  << "sillDepth(w) = w / 10\n";
  setenv("XDG_CACHE_HOME", (dir / "cache").c_str(), 1);
  std::string uri = "file://" + (dir / "house.sg").string();
  std::string text =
      "import parts : \"parts.sg\"\n"
      "import facades : \"std:facades\"\n"
      "Lot --> extrude(10) comp(f) { front : facades.Facade | side : W }\n"
      "W --> parts.Window(parts.sillDepth(12))\n";
  std::vector<json> m = Opened(text, uri);
  m.push_back(Request(2, "textDocument/hover", AtUri(uri, 3, 14)));       // parts.Window
  m.push_back(Request(3, "textDocument/definition", AtUri(uri, 3, 14)));
  m.push_back(Request(4, "textDocument/definition", AtUri(uri, 2, 45)));  // facades.Facade
  m.push_back(Request(5, "textDocument/hover", AtUri(uri, 3, 28)));       // parts.sillDepth
  m.push_back(Request(6, "textDocument/completion", AtUri(uri, 3, 6)));
  Session s = RunSession(m);
  std::vector<json> pubs = s.Notifications("textDocument/publishDiagnostics");
  ASSERT_EQ(pubs.size(), 1u);
  EXPECT_TRUE(pubs[0]["params"]["diagnostics"].empty()) << pubs[0].dump();
  std::string hover = s.Reply(2)["result"]["contents"]["value"];
  EXPECT_NE(hover.find("parts.Window(w) -->"), std::string::npos) << hover;
  EXPECT_NE(hover.find("A window with a sill"), std::string::npos) << hover;
  EXPECT_NE(hover.find("parts.sg, line 2"), std::string::npos) << hover;
  const json& def = s.Reply(3)["result"];
  EXPECT_EQ(def["uri"], "file://" + (dir / "parts.sg").string());
  EXPECT_EQ(def["range"]["start"]["line"], 1);
  const json& std_def = s.Reply(4)["result"];
  std::string std_uri = std_def.value("uri", "");
  ASSERT_EQ(std_uri.rfind("file://", 0), 0u) << std_def.dump();
  std::ifstream module(std_uri.substr(7));
  std::string line;
  for (int i = 0; i <= std_def["range"]["start"]["line"].get<int>(); ++i) std::getline(module, line);
  EXPECT_EQ(line.rfind("Facade", 0), 0u) << line;
  std::string fn = s.Reply(5)["result"]["contents"]["value"];
  EXPECT_NE(fn.find("parts.sillDepth(w) = w / 10"), std::string::npos) << fn;
  std::set<std::string> labels;
  for (const json& item : s.Reply(6)["result"]) labels.insert(item["label"]);
  for (const char* want : {"parts.Window", "parts.sillDepth", "facades.Facade", "set", "size"}) {
    EXPECT_TRUE(labels.count(want)) << want;
  }
  unsetenv("XDG_CACHE_HOME");
  fs::remove_all(dir);
}

TEST(Lsp, LocalVariablesHaveHoverAndDefinition) {
  std::vector<json> m = Opened("Lot with (h := 10; w := h / 2) --> extrude(w) X.\n");
  m.push_back(Request(2, "textDocument/hover", At(0, 43)));       // w in extrude(w)
  m.push_back(Request(3, "textDocument/definition", At(0, 24)));  // h in h / 2
  Session s = RunSession(m);
  std::string hover = s.Reply(2)["result"]["contents"]["value"];
  EXPECT_NE(hover.find("local variable"), std::string::npos) << hover;
  EXPECT_NE(hover.find("w := h / 2"), std::string::npos) << hover;
  const json& def = s.Reply(3)["result"];
  EXPECT_EQ(def["range"]["start"]["character"], 10) << def.dump();
}

// The VS Code extension's highlighting names every operation and built-in the
// compiler knows, so a new one cannot be left out of it.
TEST(VsCode, HighlightingKnowsEveryOperationAndBuiltin) {
  std::ifstream in(std::string(SG_SOURCE_DIR) + "/editors/vscode/syntaxes/splitgram.tmLanguage.json");
  ASSERT_TRUE(in) << "editors/vscode/syntaxes/splitgram.tmLanguage.json";
  json grammar = json::parse(in);
  auto words_of = [&](const std::string& scope) {
    std::set<std::string> words;
    for (const json& p : grammar["patterns"]) {
      if (p.value("name", "") != scope) continue;
      std::string m = p["match"];
      size_t open = m.find("\\b(") + 3, close = m.find(')', open);
      std::stringstream list(m.substr(open, close - open));
      for (std::string w; std::getline(list, w, '|');) words.insert(w);
    }
    return words;
  };
  std::set<std::string> ops = words_of("entity.name.function.operation.splitgram");
  std::set<std::string> builtins = words_of("support.function.builtin.splitgram");
  for (int i = 0; i < ir::kOperationCount; ++i) {
    EXPECT_TRUE(ops.count(ir::InfoOf(static_cast<ir::OpKind>(i)).name)) << ir::InfoOf(static_cast<ir::OpKind>(i)).name;
  }
  for (int i = 0; i < ir::kBuiltinCount; ++i) {
    EXPECT_TRUE(builtins.count(ir::InfoOf(static_cast<ir::BuiltinKind>(i)).name))
        << ir::InfoOf(static_cast<ir::BuiltinKind>(i)).name;
  }
  std::ifstream pkg(std::string(SG_SOURCE_DIR) + "/editors/vscode/package.json");
  json manifest = json::parse(pkg);
  EXPECT_EQ(manifest["contributes"]["grammars"][0]["path"], "./syntaxes/splitgram.tmLanguage.json");
  EXPECT_EQ(manifest["main"], "./extension.js");
}

TEST(Lsp, GarbageAndUnknownMethodsDoNotStopTheServer) {
  std::vector<json> m = Opened(kText);
  m.push_back(Request(2, "textDocument/frobnicate", At(0, 0)));
  m.push_back(Request(3, "textDocument/hover", {{"textDocument", {{"uri", "file:///nope.sg"}}}, {"position", {{"line", 0}, {"character", 0}}}}));
  m.push_back(Request(4, "textDocument/hover", At(500, 500)));
  m.push_back(Request(5, "shutdown", nullptr));
  Session s = RunSession(m);
  EXPECT_EQ(s.Reply(2)["error"]["code"], -32601);
  EXPECT_EQ(s.Reply(3)["error"]["code"], -32602);
  EXPECT_TRUE(s.Reply(4)["result"].is_null());
  EXPECT_TRUE(s.Reply(5).contains("result"));
}

}  // namespace
}  // namespace sg::lsp

// Runs golden `.sg` tests: each file carries its expectations inline.
//
//   // args: --scope 10x3x0 --attr floors=2      how to derive it (optional)
//   Lot --> extrude(hieght) X.
//   // expect error 17: undefined name `hieght` [E0203]
//   ...
//   // mesh triangles: 12                        summary of the derived mesh
//
// An `expect` line refers to the nearest code line above it; `-` (no location)
// or a file name (a diagnostic in an imported file) in place of the column puts
// it at the top of the file. Files named fail_* must report an error;
// the others must not, and are derived and summarised. `--autoupdate` rewrites
// the expectations from what splitgram does now, for review as a diff.
// Derivations run in the interpreter; with the JIT built, each runs again
// under --engine jit and must give the same diagnostics and GLB bytes.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "compiler/check/check.h"
#include "driver/lots.h"
#include "runtime/export/export.h"
#include "runtime/interp/derive.h"
#include "runtime/jit/jit.h"

namespace fs = std::filesystem;
using namespace sg;

namespace {

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string DiagText(const DeriveResult& r) {
  std::string out;
  for (const Diagnostic& d : r.diagnostics) out += fmt::format("{} {}:{} {}\n", static_cast<int>(d.kind), d.span.file, d.span.begin, d.message);
  for (const std::string& l : r.log) out += "print: " + l + "\n";
  return out;
}

// The same derivation by native code (--engine jit) must give the
// interpreter's bytes: diagnostics, print() lines and the GLB written.
// Empty when it does; else what differs.
std::string EngineMismatch(const ir::Program& program, const std::vector<StartShape>& starts, DeriveOptions d,
                           const DeriveResult& interp) {
  d.engine = Engine::Jit;
  DeriveResult jit = Derive(program, starts, d);
  if (DiagText(jit) != DiagText(interp)) return "diagnostics or print() lines differ:\n" + DiagText(jit);
  if (!interp.ok()) return "";
  std::string base = (fs::temp_directory_path() / fmt::format("sg_golden_{}", ::getpid())).string();
  std::string error;
  if (!WriteMesh(interp.mesh, base + "_interp.glb", MeshFormat::Glb, error) ||
      !WriteMesh(jit.mesh, base + "_jit.glb", MeshFormat::Glb, error)) {
    return "cannot write the meshes: " + error;
  }
  bool same = Bytes(base + "_interp.glb") == Bytes(base + "_jit.glb");
  fs::remove(base + "_interp.glb");
  fs::remove(base + "_jit.glb");
  return same ? "" : "the GLB bytes differ";
}

struct Options {
  std::string start;
  std::string scope;
  std::vector<std::string> lots;
  std::string lots_file;
  std::vector<std::pair<std::string, std::string>> attrs;
  uint64_t seed = 0;
  uint64_t max_shapes = 0;
  uint32_t max_depth = 0;
  bool missing_assets_warn = false;
};

std::vector<std::string> SplitArgs(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false, any = false;
  for (char c : s) {
    if (c == '"') {
      quoted = !quoted;
      any = true;
    } else if (std::isspace(static_cast<unsigned char>(c)) && !quoted) {
      if (any || !cur.empty()) out.push_back(cur);
      cur.clear();
      any = false;
    } else {
      cur += c;
    }
  }
  if (any || !cur.empty()) out.push_back(cur);
  return out;
}

bool ParseOptions(const std::string& line, Options& o, std::string& error) {
  std::vector<std::string> a = SplitArgs(line);
  for (size_t i = 0; i < a.size(); ++i) {
    auto next = [&]() -> std::string { return i + 1 < a.size() ? a[++i] : std::string(); };
    if (a[i] == "--start") {
      o.start = next();
    } else if (a[i] == "--scope") {
      o.scope = next();
    } else if (a[i] == "--lot") {
      o.lots.push_back(next());
    } else if (a[i] == "--lots") {
      o.lots_file = next();
    } else if (a[i] == "--seed") {
      o.seed = std::stoull(next());
    } else if (a[i] == "--max-shapes") {
      o.max_shapes = std::stoull(next());
    } else if (a[i] == "--max-depth") {
      o.max_depth = static_cast<uint32_t>(std::stoul(next()));
    } else if (a[i] == "--missing-assets") {
      o.missing_assets_warn = next() == "warn";
    } else if (a[i] == "--attr") {
      std::string kv = next();
      size_t eq = kv.find('=');
      if (eq == std::string::npos) {
        error = "--attr needs NAME=VALUE";
        return false;
      }
      o.attrs.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else {
      error = fmt::format("unknown golden option `{}`", a[i]);
      return false;
    }
  }
  return true;
}

const std::regex kExpect(R"(^\s*// expect (error|warning|note) (\d+|-|[\w.-]+\.sg): (.*)$)");
const std::regex kMesh(R"(^\s*// mesh (.*)$)");
const std::regex kArgs(R"(^\s*// args: (.*)$)");

struct Expectation {
  // 0 for diagnostics without a location.
  uint32_t line = 0;
  std::string text;
  bool operator<(const Expectation& o) const { return std::tie(line, text) < std::tie(o.line, o.text); }
  bool operator==(const Expectation& o) const { return line == o.line && text == o.text; }
};

std::string ExpectText(const Diagnostic& d, const SourceManager& sm, uint32_t& line) {
  std::string col = "-";
  line = 0;
  if (d.span.valid() && d.span.file == 0) {
    LineCol lc = sm.file(0).Locate(d.span.begin);
    line = lc.line;
    col = std::to_string(lc.col);
  } else if (d.span.valid() && d.span.file < sm.size()) {
    col = fmt::format("{}", fs::path(sm.file(d.span.file).path()).filename().string());
  }
  return fmt::format("{} {}: {} [{}]", SeverityName(d.severity), col, d.message, InfoOf(d.kind).code);
}

struct Outcome {
  std::vector<Expectation> diags;
  std::vector<std::string> mesh;
  bool has_errors = false;
};

Outcome RunFile(const std::string& path, const std::string& text, const Options& o) {
  Outcome out;
  CheckOptions co;
  co.start_rule = o.start;
  co.start_scope = KnownScope(o.scope);
  DiagnosticEngine diags;
  Compilation c = CompileText(path, text, diags, co);
  std::vector<Diagnostic> all = diags.diagnostics();
  out.has_errors = diags.has_errors();
  if (!out.has_errors && c.program) {
    std::vector<StartShape> starts;
    std::vector<std::pair<std::string, ir::Value>> attrs;
    for (const auto& [k, v] : o.attrs) {
      int a = c.program->FindAttr(k);
      ir::Value val;
      std::string e;
      if (a >= 0 && ParseAttrValue(c.program->attrs[a], v, val, e)) attrs.emplace_back(k, val);
    }
    AttrLookup lookup = NumericAttrs(*c.program, attrs);
    std::string error;
    for (const std::string& lot : o.lots) {
      StartShape s;
      if (!ParseLot(lot, lookup, s.footprint, error)) out.mesh.push_back("setup error: " + error);
      starts.push_back(s);
    }
    if (!o.lots_file.empty()) {
      std::string p = (fs::path(path).parent_path() / o.lots_file).string();
      if (!LoadGeoJsonLots(p, *c.program, starts, error)) out.mesh.push_back("setup error: " + error);
    }
    if (starts.empty()) {
      // As `derive` does: --scope (a recorded lot stretched to it), else the
      // grammar's own start shape, else the default lot.
      StartShape s = RecordedStart(*c.program);
      if (!o.scope.empty()) {
        geo::Vec3 box;
        ParseScope(o.scope, box, error);
        s = ScopeStart(*c.program, box);
      }
      starts.push_back(s);
    }
    for (StartShape& s : starts) {
      for (const auto& kv : attrs) s.attrs.push_back(kv);
    }
    DeriveOptions d;
    d.seed = o.seed;
    if (o.max_shapes) d.limits.max_shapes = o.max_shapes;
    if (o.max_depth) d.limits.max_depth = o.max_depth;
    d.missing_assets_warn = o.missing_assets_warn;
    d.engine = Engine::Interp;
    DeriveResult r = Derive(*c.program, starts, d);
    if (jit::Available()) {
      std::string mismatch = EngineMismatch(*c.program, starts, d, r);
      if (!mismatch.empty()) out.mesh.push_back("engine mismatch (--engine jit against interp): " + mismatch);
    }
    for (const Diagnostic& diag : r.diagnostics) {
      all.push_back(diag);
      if (diag.severity == Severity::Error) out.has_errors = true;
    }
    if (r.ok()) {
      std::istringstream lines(FormatSummary(Summarize(r.mesh)));
      for (std::string l; std::getline(lines, l);) out.mesh.push_back(l);
      for (const std::string& l : r.log) out.mesh.push_back("print: " + l);
    }
  }
  for (const Diagnostic& d : all) {
    Expectation e;
    e.text = ExpectText(d, c.sources, e.line);
    out.diags.push_back(e);
  }
  std::sort(out.diags.begin(), out.diags.end());
  return out;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Rewrites the file's expectation lines from an outcome.
std::string Rewrite(const std::vector<std::string>& lines, const Outcome& got) {
  std::vector<std::string> code;
  std::vector<uint32_t> original_line;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (std::regex_match(lines[i], kExpect) || std::regex_match(lines[i], kMesh)) continue;
    code.push_back(lines[i]);
    original_line.push_back(static_cast<uint32_t>(i + 1));
  }
  while (!code.empty() && code.back().empty()) {
    code.pop_back();
    original_line.pop_back();
  }
  std::string out;
  for (const Expectation& e : got.diags) {
    if (e.line == 0) out += "// expect " + e.text + "\n";
  }
  for (size_t i = 0; i < code.size(); ++i) {
    out += code[i] + "\n";
    std::string indent = code[i].substr(0, code[i].find_first_not_of(" \t") == std::string::npos
                                                ? 0
                                                : code[i].find_first_not_of(" \t"));
    for (const Expectation& e : got.diags) {
      if (e.line == original_line[i]) out += indent + "// expect " + e.text + "\n";
    }
  }
  if (!got.mesh.empty()) {
    out += "\n";
    for (const std::string& m : got.mesh) out += "// mesh " + m + "\n";
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  bool update = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--autoupdate") {
      update = true;
    } else if (fs::is_directory(a)) {
      for (auto& e : fs::recursive_directory_iterator(a)) {
        if (e.path().extension() == ".sg") files.push_back(e.path().string());
      }
    } else {
      files.push_back(a);
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::cerr << "usage: sg_golden [--autoupdate] FILE.sg|DIR ...\n";
    return 2;
  }
  int failures = 0;
  for (const std::string& path : files) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    std::vector<std::string> lines = Lines(text);
    Options opts;
    std::vector<Expectation> want;
    std::vector<std::string> want_mesh;
    uint32_t last_code = 0;
    std::string error;
    for (size_t i = 0; i < lines.size(); ++i) {
      std::smatch m;
      if (std::regex_match(lines[i], m, kExpect)) {
        std::string col = m[2];
        // `-` and a file name (a diagnostic in an imported file) have no line here.
        bool here = std::isdigit(static_cast<unsigned char>(col[0])) != 0;
        want.push_back({here ? last_code : 0u, fmt::format("{} {}: {}", std::string(m[1]), col, std::string(m[3]))});
      } else if (std::regex_match(lines[i], m, kMesh)) {
        want_mesh.push_back(m[1]);
      } else {
        if (std::regex_match(lines[i], m, kArgs) && !ParseOptions(m[1], opts, error)) {
          std::cerr << fmt::format("{}:{}: {}\n", path, i + 1, error);
          ++failures;
        }
        last_code = static_cast<uint32_t>(i + 1);
      }
    }
    std::sort(want.begin(), want.end());
    Outcome got = RunFile(path, text, opts);
    bool fail_name = fs::path(path).filename().string().rfind("fail_", 0) == 0;
    bool ok = got.diags == want && got.mesh == want_mesh;
    std::string naming;
    if (fail_name && !got.has_errors) naming = "a fail_ test must report an error";
    if (!fail_name && got.has_errors) naming = "a test with errors must be named fail_*";
    if (update) {
      std::string fresh = Rewrite(lines, got);
      if (fresh != text) {
        std::ofstream(path, std::ios::binary) << fresh;
        std::cout << "updated " << path << "\n";
      }
      if (!naming.empty()) {
        std::cout << path << ": " << naming << "\n";
        ++failures;
      }
      continue;
    }
    if (!ok || !naming.empty()) {
      ++failures;
      std::cout << "FAIL " << path << "\n";
      if (!naming.empty()) std::cout << "  " << naming << "\n";
      for (const Expectation& e : want) {
        if (std::find(got.diags.begin(), got.diags.end(), e) == got.diags.end()) {
          std::cout << fmt::format("  missing  line {}: {}\n", e.line, e.text);
        }
      }
      for (const Expectation& e : got.diags) {
        if (std::find(want.begin(), want.end(), e) == want.end()) {
          std::cout << fmt::format("  unexpected line {}: {}\n", e.line, e.text);
        }
      }
      if (got.mesh != want_mesh) {
        std::cout << "  mesh expected:\n";
        for (const auto& l : want_mesh) std::cout << "    " << l << "\n";
        std::cout << "  mesh got:\n";
        for (const auto& l : got.mesh) std::cout << "    " << l << "\n";
      }
    }
  }
  std::cout << fmt::format("{} passed, {} failed\n", files.size() - std::min<size_t>(failures, files.size()),
                           failures);
  return failures == 0 ? 0 : 1;
}

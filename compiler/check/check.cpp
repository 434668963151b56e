#include "compiler/check/check.h"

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

namespace sg {

namespace fs = std::filesystem;

namespace check {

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

void Checker::Run() {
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

}  // namespace check

namespace {

using check::Checker;

Compilation CompileLoaded(Compilation c, DiagnosticEngine& diags, const CheckOptions& options) {
  c.files.push_back(Parse(c.sources, 0, diags, options.parse_limits));
  Checker checker(c, diags, options);
  checker.Run();
  c.program->attr_order = checker.attr_order_;
  ir::NumberExprs(*c.program);
  diags.DropCascades(c.sources);
  diags.Sort();
  return c;
}

}  // namespace

bool ReadFile(const std::string& path, std::string& out, std::string& error, uint64_t max_bytes,
              const char* limit_hint) {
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
    error = fmt::format("it is {} bytes, more than the limit of {} bytes{}", size, max_bytes, limit_hint);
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

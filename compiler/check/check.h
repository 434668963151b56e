// The checker: resolves names, types expressions, lowers rule bodies to IR and
// runs the static analyses (unused and unreachable rules, probabilities, split
// sizes that cannot fit, recursion without a size-reducing step). It reports
// every problem it finds and substitutes poison so that one mistake does not
// cause a second report.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compiler/ast/ast.h"
#include "compiler/base/diagnostics.h"
#include "compiler/base/project.h"
#include "compiler/base/source.h"
#include "compiler/ir/ir.h"
#include "compiler/parse/parse.h"

namespace sg {

struct CheckOptions {
  // Overrides `@StartRule` (`--start`).
  std::string start_rule;
  // A start scope size known in advance (`--scope WxHxD`), for split-fit checks.
  std::optional<std::array<double, 3>> start_scope;
  ParseLimits parse_limits;
  // Largest grammar file read (bytes).
  uint64_t max_file_bytes = 64ull << 20;
  // The project imports and assets resolve in (compiler/base/project.h).
  ProjectOptions project;
  // `check` of a file with declarations but no rules (a library to import):
  // a warning (W0115) instead of E0108, which derive keeps.
  bool library_ok = false;
};

struct Compilation {
  SourceManager sources;
  // Parsed files, the main file first, then imports in load order.
  std::vector<ast::File> files;
  // Null only when the main file could not be read; otherwise complete, with
  // poison where errors were reported.
  std::unique_ptr<ir::Program> program;
  // The file each import loaded: (importing file id, import path as written)
  // -> file id in `sources`.
  std::map<std::pair<uint32_t, std::string>, uint32_t> import_files;
};

// Reads, parses and checks a grammar file and its imports. I/O failures of the
// main file are reported as diagnostics without a span (exit code 2 territory:
// see `Compilation::program == nullptr`).
Compilation CompileFile(const std::string& path, DiagnosticEngine& diags, const CheckOptions& options = {});
// The same for text held in memory (tests, the language server, fuzzing).
Compilation CompileText(const std::string& path, std::string text, DiagnosticEngine& diags,
                        const CheckOptions& options = {});

// W0009 when DecodeSourceText had to read a file as Windows-1252.
void ReportEncoding(uint32_t file_id, const DecodedSource& decoded, DiagnosticEngine& diags);

// Reads a whole file; false with a reason on failure (a directory, a FIFO or
// device, no such file) or when it exceeds max_bytes, the reason then ending
// with `limit_hint` (how to raise the limit, or "" where no option does).
bool ReadFile(const std::string& path, std::string& out, std::string& error, uint64_t max_bytes,
              const char* limit_hint = " (raise it with `--max-file-bytes`)");

}  // namespace sg

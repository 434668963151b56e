#include "compiler/check/cga_coverage.h"

#include <map>

#include <fmt/format.h>

#include "compiler/check/cga_names.h"
#include "compiler/ir/ir.h"

namespace sg {

namespace {

struct RefLine {
  CgaKind kind;
  const char* name;
  const char* group;
  const char* difference;
};

const RefLine kReference[] = {
#define CGA_REF(kind, name, group, difference) {CgaKind::kind, name, group, difference},
#include "compiler/check/cga_reference.def"
#undef CGA_REF
};

CgaState StateOf(const RefLine& r) {
  std::string name = r.name;
  bool differs = r.difference[0] != '\0';
  CgaState yes = differs ? CgaState::SupportedWithDifference : CgaState::Supported;
  switch (r.kind) {
    case CgaKind::Operation:
      if (ir::FindOperation(name) || ApproximatedCgaOperations().count(name)) return yes;
      if (NonGeometricCgaOperations().count(name)) return CgaState::SupportedWithDifference;
      return IgnoredCgaOperations().count(name) ? CgaState::Ignored : CgaState::Unsupported;
    case CgaKind::Function:
      return ir::FindBuiltin(name) || ir::FindShapeAttr(name) ? yes : CgaState::Unsupported;
    case CgaKind::ShapeAttr:
      return ir::FindShapeAttr(name) ? yes : CgaState::Unsupported;
    case CgaKind::Annotation:
      // Every annotation is read; the ones the checker does not know warn (W0106).
      return QuietAnnotations().count(name.substr(1)) ? yes : CgaState::Ignored;
    case CgaKind::Keyword:
      return yes;
  }
  return CgaState::Unsupported;
}

}  // namespace

const char* NameOf(CgaKind k) {
  switch (k) {
    case CgaKind::Operation:
      return "Operations";
    case CgaKind::Function:
      return "Built-in functions";
    case CgaKind::ShapeAttr:
      return "Shape attributes";
    case CgaKind::Annotation:
      return "Annotations";
    case CgaKind::Keyword:
      return "Language";
  }
  return "";
}

const char* NameOf(CgaState s) {
  switch (s) {
    case CgaState::Supported:
      return "supported";
    case CgaState::SupportedWithDifference:
      return "supported, with a difference";
    case CgaState::Ignored:
      return "accepted with a warning, no effect";
    case CgaState::Unsupported:
      return "not supported";
  }
  return "";
}

std::vector<CgaEntry> CgaCoverage() {
  std::vector<CgaEntry> out;
  for (const RefLine& r : kReference) out.push_back({r.kind, r.name, r.group, r.difference, StateOf(r)});
  return out;
}

std::string CgaCoverageMarkdown() {
  static constexpr CgaKind kKinds[] = {CgaKind::Operation, CgaKind::Function, CgaKind::ShapeAttr,
                                       CgaKind::Annotation, CgaKind::Keyword};
  std::vector<CgaEntry> entries = CgaCoverage();
  std::string md =
      "# CGA coverage\n\n"
      "What splitgram does with each entry of CityEngine's CGA reference (the index of\n"
      "operations, shape attributes, built-in functions and annotations, 2021.0 to 2025.0).\n"
      "Generated: `build/tests/sg_cga_coverage > docs/cga-coverage.md`. The entries are\n"
      "`compiler/check/cga_reference.def`; their states come from the tables the checker\n"
      "uses, so this page cannot drift, and a test fails when it is stale or when a\n"
      "supported entry has no golden test.\n\n"
      "States:\n"
      "- **supported**: checked and derived as CityEngine does;\n"
      "- **supported, with a difference**: derived, with the difference given;\n"
      "- **accepted with a warning, no effect**: the file checks and derives, the\n"
      "  operation warns (W0307) and changes nothing;\n"
      "- **not supported**: an error where it is used.\n\n"
      "What still stops public rule files, by construct, is in `tests/cga-corpus/README.md`.\n\n"
      "## Counts\n\n| | supported | with a difference | accepted, no effect | not supported | all |\n"
      "|---|---|---|---|---|---|\n";
  for (CgaKind k : kKinds) {
    int n[4] = {0, 0, 0, 0}, all = 0;
    for (const CgaEntry& e : entries) {
      if (e.kind != k) continue;
      ++n[static_cast<int>(e.state)];
      ++all;
    }
    md += fmt::format("| {} | {} | {} | {} | {} | {} |\n", NameOf(k), n[0], n[1], n[2], n[3], all);
  }
  for (CgaKind k : kKinds) {
    md += fmt::format("\n## {}\n\n| name | group | state | difference, or what is missing |\n|---|---|---|---|\n",
                      NameOf(k));
    for (const CgaEntry& e : entries) {
      if (e.kind != k) continue;
      // A `|` in a note would end its cell.
      std::string note;
      for (char ch : std::string(e.difference)) note += ch == '|' ? std::string("\\|") : std::string(1, ch);
      md += fmt::format("| `{}` | {} | {} | {} |\n", e.name, e.group, NameOf(e.state), note);
    }
  }
  return md;
}

}  // namespace sg

// How much of CityEngine's CGA reference splitgram covers: each entry of
// cga_reference.def with the state the checker's own tables give it.
// docs/cga-coverage.md is this, printed (tests/cga_coverage_tool.cpp); a test
// fails when the file is stale and when a supported entry has no golden test.
#pragma once

#include <string>
#include <vector>

namespace sg {

enum class CgaKind { Operation, Function, ShapeAttr, Annotation, Keyword };
enum class CgaState {
  Supported,
  SupportedWithDifference,
  // Accepted with a warning; no geometric effect.
  Ignored,
  Unsupported,
};

struct CgaEntry {
  CgaKind kind;
  std::string name;
  std::string group;
  std::string difference;
  CgaState state;
};

std::vector<CgaEntry> CgaCoverage();
const char* NameOf(CgaKind k);
const char* NameOf(CgaState s);
std::string CgaCoverageMarkdown();

}  // namespace sg

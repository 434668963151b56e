// Every declared diagnostic code has a golden test that triggers it, or an
// entry in the allow-list below with the reason it cannot have one.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "compiler/base/diagnostics.h"

namespace sg {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::string> kUntested = {
    {"E0006", "bytes that are not text cannot live in a golden file that must itself be text; see parse_test.cpp"},
    {"W0009", "a Latin-1 golden file would not pass fmt --check (fmt writes UTF-8); see parse_test.cpp and the "
              "latin1_grammar case in tests/bad/manifest.json"},
    {"W0115", "only `check` reports it (golden tests derive, and derive refuses a file without rules); see "
              "cga_files_test.cpp"},
    {"E0007", "deep nesting needs a 100 KB file; see parse_test.cpp"},
    {"E0008", "needs a file over the size limit; see cli_test.cpp"},
    {"W0604", "reserved for geometry repairs reported during derivation"},
};

TEST(DiagnosticCoverage, EveryCodeHasAGoldenTest) {
  std::set<std::string> seen;
  for (const char* dir : {"/tests/golden", "/examples"}) {
    for (auto& e : fs::recursive_directory_iterator(std::string(SG_SOURCE_DIR) + dir)) {
      if (e.path().extension() != ".sg") continue;
      std::ifstream in(e.path());
      std::stringstream ss;
      ss << in.rdbuf();
      std::string text = ss.str();
      for (size_t p = text.find("// expect "); p != std::string::npos; p = text.find("// expect ", p + 1)) {
        size_t eol = text.find('\n', p);
        std::string line = text.substr(p, eol - p);
        size_t lb = line.rfind('[');
        if (lb != std::string::npos && line.size() >= lb + 7) seen.insert(line.substr(lb + 1, 5));
      }
    }
  }
  for (DiagKind k : AllDiagKinds()) {
    std::string code(InfoOf(k).code);
    if (kUntested.count(code)) {
      EXPECT_EQ(seen.count(code), 0u) << code << " has a golden test now; drop it from the allow-list";
      continue;
    }
    EXPECT_EQ(seen.count(code), 1u) << code << " (" << InfoOf(k).message << ") has no golden test";
  }
}

}  // namespace
}  // namespace sg

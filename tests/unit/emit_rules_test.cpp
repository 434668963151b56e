// The passes over an extracted grammar's rules (extractor/emit_rules.h):
// rules that print alike merge, chains inline, and a family's numbers close
// up after merging.
#include "extractor/emit_rules.h"

#include <gtest/gtest.h>

#include <string>

#include "compiler/ast/ast_print.h"
#include "compiler/parse/parse.h"

namespace sg {
namespace {

using extract::detail::CompactNames;
using extract::detail::MergeEqualRules;

// The grammar `text` passed through `pass`, printed.
template <typename Pass>
std::string After(const std::string& text, Pass pass) {
  SourceManager sm;
  uint32_t id = sm.Add("t.sg", text);
  DiagnosticEngine diags;
  ast::File f = Parse(sm, id, diags);
  EXPECT_FALSE(diags.has_errors()) << text;
  pass(f.decls);
  SourceFile empty("t.sg", "");
  return ast::Print(f, empty);
}

TEST(EmitRules, RulesThatPrintAlikeMergeAndTheirCallersFollow) {
  const std::string out = After(
      "Mass --> comp(f) { front : Facade | back : Facade2 }\n"
      "Facade --> split(y) { ~3 : Floor }\n"
      "Facade2 --> split(y) { ~3 : Floor2 }\n"
      "Floor --> color(\"#ffffff\")\n"
      "Floor2 --> color(\"#ffffff\")\n",
      [](std::vector<ast::Decl>& d) { MergeEqualRules(d); });
  EXPECT_EQ(out,
            "Mass --> comp(f) { front : Facade | back : Facade }\n"
            "Facade --> split(y) { ~3 : Floor }\n"
            "Floor --> color(\"#ffffff\")\n");
}

TEST(EmitRules, AFamilysNumbersCloseUpSkippingNamesTaken) {
  // Facade2 and Facade4 are what merging left: they become Facade and
  // Facade2. SideFacade is no family asked for: SideFacade2 keeps its name.
  const std::string out = After(
      "Mass --> comp(f) { front : Facade2 | back : Facade4 | left : SideFacade2 }\n"
      "Facade2 --> X\n"
      "Facade4 --> X\n"
      "SideFacade2 --> X\n"
      "SideFacade --> X\n",
      [](std::vector<ast::Decl>& d) { CompactNames(d, {"Facade"}); });
  EXPECT_EQ(out,
            "Mass --> comp(f) { front : Facade | back : Facade2 | left : SideFacade2 }\n"
            "Facade --> X\n"
            "Facade2 --> X\n"
            "SideFacade2 --> X\n"
            "SideFacade --> X\n");
  // A name another declaration has is skipped: Facade is taken, so
  // Facade3 becomes Facade2.
  const std::string taken = After(
      "Mass --> comp(f) { front : Facade3 }\n"
      "Facade3 --> X\n"
      "attr Facade = 1\n",
      [](std::vector<ast::Decl>& d) { CompactNames(d, {"Facade"}); });
  EXPECT_NE(taken.find("front : Facade2 }"), std::string::npos) << taken;
  EXPECT_NE(taken.find("Facade2 --> X"), std::string::npos) << taken;
}

}  // namespace
}  // namespace sg

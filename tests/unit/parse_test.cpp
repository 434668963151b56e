// The parser fence on hostile text: it reports, never crashes or hangs.
#include <gtest/gtest.h>

#include "compiler/check/check.h"

namespace sg {
namespace {

std::vector<std::string> Codes(const std::string& text) {
  DiagnosticEngine diags;
  CompileText("t.sg", text, diags);
  std::vector<std::string> codes;
  for (const Diagnostic& d : diags.diagnostics()) codes.emplace_back(InfoOf(d.kind).code);
  return codes;
}

bool Has(const std::vector<std::string>& codes, const std::string& code) {
  return std::find(codes.begin(), codes.end(), code) != codes.end();
}

TEST(Parse, DeepNestingIsRefusedNotOverflowed) {
  std::string deep = "attr a = " + std::string(100000, '(') + "1" + std::string(100000, ')') + "\nLot --> X.";
  EXPECT_TRUE(Has(Codes(deep), "E0007"));
}

TEST(Parse, TextNoEncodingGivesIsReported) {
  // 0x81 is undefined in Windows-1252 and 0x02 is a control: not text.
  EXPECT_TRUE(Has(Codes("Lot --> X.\nattr s = \"\xff\x81\"\n"), "E0006"));
  EXPECT_TRUE(Has(Codes("Lot --> X.\nattr s = \"\xff\x02\"\n"), "E0006"));
}

TEST(Parse, MalformedUtf8IsRecodedOrRejectedBeforeAntlrSeesIt) {
  // Found by fuzz_grammar: an overlong form made ANTLR's converter throw. Each
  // is now read as Windows-1252 (W0009) or refused as not text (E0006).
  for (const char* bad : {"\xc0\x93", "\xc1\xbf", "\xe0\x80\x80", "\xed\xa0\x80", "\xf4\x90\x80\x80",
                          "\xf5\x80\x80\x80", "\xe2\x82", "\x80"}) {
    std::vector<std::string> codes = Codes(std::string("Lot --> X.\n// ") + bad + "\n");
    EXPECT_TRUE(Has(codes, "W0009") || Has(codes, "E0006")) << ::testing::PrintToString(bad);
    std::string text = bad;
    DecodedSource d = DecodeSourceText(text);
    if (d.encoding == SourceEncoding::Windows1252) {
      EXPECT_EQ(FirstInvalidUtf8(text), std::string::npos);
    }
  }
  EXPECT_TRUE(Codes("Lot --> X.\n// caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x8f\xa0\n").empty()) << "valid UTF-8 passes";
}

TEST(Parse, Latin1IsReadAsWindows1252AndKeepsEveryCharacter) {
  // "Gr\xfc\xdfe \x80" in Windows-1252 is "Grüße €"; a UTF-8 "é" before it stays.
  std::string text = "caf\xc3\xa9 Gr\xfc\xdf" "e \x80";
  DecodedSource d = DecodeSourceText(text);
  EXPECT_EQ(d.encoding, SourceEncoding::Windows1252);
  EXPECT_EQ(d.first_bad, 8u);
  EXPECT_EQ(text, "caf\xc3\xa9 Gr\xc3\xbc\xc3\x9f" "e \xe2\x82\xac");
  std::vector<std::string> codes = Codes("attr s = \"Gr\xfc\xdf" "e\"\nLot --> extrude(len(s)) X.\n");
  EXPECT_TRUE(Has(codes, "W0009"));
  EXPECT_FALSE(Has(codes, "E0006"));
}

TEST(Parse, BracesAroundSplitPartsWithoutAStarAreThePartsOnce) {
  DiagnosticEngine diags;
  Compilation c = CompileText("t.sg", "Lot --> split(x) { { ~1 : A. } | 2 : B. | { ~1 : C. | 1 : D. } }\n", diags);
  ASSERT_FALSE(diags.has_errors());
  ASSERT_EQ(c.files.size(), 1u);
  const ast::Element& split = c.files[0].decls[0].body->elements[0];
  ASSERT_EQ(split.parts.size(), 4u);
  for (const ast::Part& p : split.parts) EXPECT_EQ(p.kind, ast::Part::Kind::Sized);
}

TEST(Parse, HugeNumbersAreNotFinite) {
  EXPECT_TRUE(Has(Codes("attr a = 1e999\nLot --> s(a, 1, 1) X."), "E0005"));
}

TEST(Parse, AVeryLongExpressionIsRefusedNotOverflowed) {
  std::string line = "attr a = 1";
  for (int i = 0; i < 200000; ++i) line += " + 1";
  EXPECT_TRUE(Has(Codes(line + "\nLot --> s(a, 1, 1) X."), "E0007"));
  std::string fine = "attr a = 1";
  for (int i = 0; i < 500; ++i) fine += " + 1";
  EXPECT_TRUE(Codes(fine + "\nLot --> s(a, 1, 1) X.").empty());
}

TEST(Parse, ATenMegabyteLineOfCommentIsFine) {
  std::string text = "// " + std::string(10 << 20, 'x') + "\nLot --> X.";
  EXPECT_TRUE(Codes(text).empty());
}

TEST(Parse, GarbageGivesErrorsNotACrash) {
  std::string garbage;
  for (int i = 0; i < 5000; ++i) garbage += static_cast<char>("{}[]()|:*~'\"-->@;,.abc123 \n"[i * 7919 % 26]);
  std::vector<std::string> codes = Codes(garbage);
  EXPECT_FALSE(codes.empty());
}

TEST(Parse, EmptyFileHasNoRules) { EXPECT_TRUE(Has(Codes(""), "E0108")); }

TEST(Parse, CgaSyntaxParses) {
  std::vector<std::string> codes = Codes(R"(version "2020.0"
@Group("Building", 1) @Order(1) @Range(min=1, max=10)
attr floors = 3
@Enum("a", "b")
attr kind = "a"
const gap = 0.5
wallColor(k) = k == "a" ? "#ffffff" : "#000000"
@StartRule
Lot --> case floors > 2 : extrude(floors * 3) Mass else : NIL
Mass --> comp(f) { front : Facade | side : Facade | top : Roof. }
Facade --> split(y) { ~3 : Floor }*
Floor --> split(x) { gap : Wall | { ~2 : Tile | 0.5 : Wall }* | gap : Wall }
Tile --> 30% : color("#ff0000") T. 20% : T. else : [ t(0, 0, -0.2) T. ]
Wall --> color(wallColor(kind)) W.
)");
  EXPECT_TRUE(codes.empty()) << ::testing::PrintToString(codes);
}

}  // namespace
}  // namespace sg

// What CityEngine rule files need: a project's lookup order and its fence,
// and the string, string-list and colour built-ins. Expected values are worked
// out by hand from CityEngine's CGA reference, not printed by the code.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "compiler/base/project.h"
#include "compiler/check/cga_coverage.h"
#include "compiler/check/check.h"
#include "compiler/ir/eval.h"
#include "runtime/interp/tables.h"
#include "tests/unit/test_support.h"

namespace sg {
namespace {

namespace fs = std::filesystem;

void Touch(const fs::path& p, const std::string& text = "Lot --> X.\n") {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

TEST(Project, TheRulesFolderMarksTheRootAndImportsLookInTheFileFolderThenTheRoot) {
  fs::path root = test::FreshTestDir("project") / "City";
  Touch(root / "rules" / "stamps" / "house.cga");
  Touch(root / "rules" / "stamps" / "near.cga");
  Touch(root / "rules" / "lib" / "facade.cga");
  Touch(root / "assets" / "glass.obj", "");
  Project p = Project::Of((root / "rules" / "stamps" / "house.cga").string(), {});
  EXPECT_EQ(fs::path(p.root()), fs::weakly_canonical(root));
  EXPECT_EQ(p.name(), "City");
  std::string from = (root / "rules" / "stamps").string();
  // Beside the importing file first, then from the project root.
  EXPECT_EQ(fs::path(p.Resolve(from, "near.cga", Project::Kind::Import).path), root / "rules" / "stamps" / "near.cga");
  EXPECT_EQ(fs::path(p.Resolve(from, "rules/lib/facade.cga", Project::Kind::Import).path),
            root / "rules" / "lib" / "facade.cga");
  // A workspace path names the project by its folder.
  EXPECT_EQ(fs::path(p.Resolve(from, "/City/rules/lib/facade.cga", Project::Kind::Import).path),
            root / "rules" / "lib" / "facade.cga");
  // Assets also look in assets/.
  EXPECT_EQ(fs::path(p.Resolve(from, "glass.obj", Project::Kind::Asset).path), root / "assets" / "glass.obj");
  EXPECT_EQ(p.Resolve(from, "glass.obj", Project::Kind::Import).error, "no such file");
}

TEST(Project, NothingOutsideTheRootIsReadUnlessAllowed) {
  fs::path base = test::FreshTestDir("project");
  fs::path root = base / "Proj";
  Touch(root / ".project", "<projectDescription/>");
  Touch(root / "g" / "main.cga");
  Touch(base / "secret.obj", "");
  Touch(base / "ESRI.lib" / "rules" / "x.cga");
  std::string from = (root / "g").string();
  Project fenced = Project::Of((root / "g" / "main.cga").string(), {});
  EXPECT_EQ(fs::path(fenced.root()), fs::weakly_canonical(root)) << ".project marks the root";
  for (const std::string& path : {std::string("../../secret.obj"), (base / "secret.obj").string()}) {
    Project::Resolved r = fenced.Resolve(from, path, Project::Kind::Asset);
    EXPECT_FALSE(r.ok()) << path;
    EXPECT_NE(r.error.find("outside the project"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("--allow-outside-project"), std::string::npos) << r.error;
  }
  Project::Resolved lib = fenced.Resolve(from, "/ESRI.lib/rules/x.cga", Project::Kind::Import);
  EXPECT_NE(lib.error.find("workspace project `ESRI.lib`, which is not here"), std::string::npos) << lib.error;

  Project open = Project::Of((root / "g" / "main.cga").string(), {"", true});
  EXPECT_EQ(fs::path(open.Resolve(from, "../../secret.obj", Project::Kind::Asset).path), base / "secret.obj");
  EXPECT_EQ(fs::path(open.Resolve(from, "/ESRI.lib/rules/x.cga", Project::Kind::Import).path),
            base / "ESRI.lib" / "rules" / "x.cga")
      << "a sibling project of the workspace, when allowed";
}

TEST(Project, AnImportOutsideTheProjectIsOneErrorAndNothingIsRead) {
  fs::path base = test::FreshTestDir("project");
  Touch(base / "lib.cga", "attr h = 3\n");
  Touch(base / "p" / ".project", "<projectDescription/>");
  Touch(base / "p" / "main.cga", "import L : \"../lib.cga\"\nLot --> extrude(L.h) X.\n");
  DiagnosticEngine diags;
  Compilation c = CompileFile((base / "p" / "main.cga").string(), diags);
  ASSERT_EQ(diags.diagnostics().size(), 1u);
  EXPECT_EQ(std::string(InfoOf(diags.diagnostics()[0].kind).code), "E0206");
  EXPECT_EQ(c.files.size(), 1u) << "the file outside was not read";
  CheckOptions allow;
  allow.project.allow_outside = true;
  DiagnosticEngine diags2;
  CompileFile((base / "p" / "main.cga").string(), diags2, allow);
  EXPECT_FALSE(diags2.has_errors());
}

TEST(Check, ALibraryFileWithoutRulesWarnsUnderCheckAndDeriveRefusesIt) {
  const char* lib = "attr floor_height = 3\nstoreys(h) = floor(h / floor_height)\n";
  CheckOptions check;
  check.library_ok = true;
  DiagnosticEngine as_check, as_derive;
  CompileText("lib.cga", lib, as_check, check);
  ASSERT_EQ(as_check.diagnostics().size(), 1u);
  EXPECT_EQ(std::string(InfoOf(as_check.diagnostics()[0].kind).code), "W0115");
  CompileText("lib.cga", lib, as_derive);
  EXPECT_TRUE(as_derive.has_errors());
  // An empty file, or one with only a version, is no library.
  for (const char* text : {"", "version \"2023.0\"\n"}) {
    DiagnosticEngine empty;
    CompileText("empty.cga", text, empty, check);
    EXPECT_TRUE(empty.has_errors()) << text;
  }
}

// CGA's material attributes: read in expressions, and set() as the
// operations they stand for (color, material, texture), one channel keeping
// the other two.
TEST(MaterialAttrs, ReadAndSetTheShapesColourAndName) {
  fs::path dir = test::FreshTestDir("material");
  const std::string grammar = (dir / "m.cga").string();
  std::ofstream(grammar)
      << "Lot --> color(\"#336699\") material(\"brick\") set(material.color.r, 1) Show\n"
         "Show --> print(material.color.rgb + \" \" + material.name + \" \" + material.color.g)\n"
         "  set(material.color.rgb, \"#00ff00\") color(material.color.g, material.color.r, 0.5) Done\n"
         "Done --> print(material.color.rgb) set(material.name, \"slate\") print(material.name) X.\n";
  test::Ran r = test::RunSplitgram("derive " + grammar + " -o " + (dir / "m.glb").string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string said = r.out + r.err;
  // #336699 with red 1; green 0x66 / 255 = 0.4.
  EXPECT_NE(said.find("print: #ff6699 brick 0.4\n"), std::string::npos) << said;
  // Green and red swapped, all three read before any is set.
  EXPECT_NE(said.find("print: #ff0080\n"), std::string::npos) << said;
  EXPECT_NE(said.find("print: slate\n"), std::string::npos) << said;
  EXPECT_EQ(said.find("W0307"), std::string::npos) << said;
}

// CGA's readStringTable and readFloatTable: CSV as CityEngine reads it.
std::vector<std::vector<std::string>> Table(const std::string& bytes) {
  ir::Array a;
  std::string error;
  EXPECT_TRUE(ParseTable(bytes, false, a, error)) << error;
  std::vector<std::vector<std::string>> rows(a.rows);
  for (uint32_t r = 0; r < a.rows; ++r) {
    for (uint32_t c = 0; c < a.columns; ++c) rows[r].push_back(a.items[r * a.columns + c].text());
  }
  return rows;
}

TEST(Tables, TheDelimiterIsDetectedAndQuotedCellsStayWhole) {
  using Rows = std::vector<std::vector<std::string>>;
  EXPECT_EQ(Table("a,b,c\r\n1, 2 ,\"x, \"\"y\"\"\"\r\n"), (Rows{{"a", "b", "c"}, {"1", "2", "x, \"y\""}}));
  EXPECT_EQ(Table("a;b\n1,5;2\n"), (Rows{{"a", "b"}, {"1,5", "2"}}));
  EXPECT_EQ(Table("a\tb\n1\t2\n"), (Rows{{"a", "b"}, {"1", "2"}}));
  EXPECT_EQ(Table("Floor  Height\n 0   10\n\n"), (Rows{{"Floor", "Height"}, {"0", "10"}}));
  // A byte-order mark dropped; short rows padded; a control character is '?'.
  EXPECT_EQ(Table("\xef\xbb\xbf"
                  "a,b,c\n1\n\x01x,y\n"),
            (Rows{{"a", "b", "c"}, {"1", "", ""}, {"?x", "y", ""}}));
  // UTF-16 little-endian with its mark: "é,1".
  EXPECT_EQ(Table(std::string("\xff\xfe\xe9\x00,\x00"
                              "1\x00",
                              8)),
            (Rows{{"\xc3\xa9", "1"}}));
  EXPECT_TRUE(Table("").empty());
  ir::Array a;
  std::string error;
  EXPECT_FALSE(ParseTable(std::string("a,\0b", 4), false, a, error));
  EXPECT_NE(error.find("not text"), std::string::npos) << error;
  // Numbers: nan where a cell is not one.
  ASSERT_TRUE(ParseTable("h,x\n3.5,-2e1\n", true, a, error)) << error;
  ASSERT_EQ(a.items.size(), 4u);
  EXPECT_TRUE(std::isnan(a.items[0].num));
  EXPECT_EQ(a.items[2].num, 3.5);
  EXPECT_EQ(a.items[3].num, -20);
}

TEST(Tables, AMissingTableIsAnErrorAtItsCall) {
  fs::path dir = test::FreshTestDir("tables");
  const std::string grammar = (dir / "t.cga").string();
  std::ofstream(grammar) << "Lot --> extrude(readFloatTable(\"none.csv\")[0, 0]) X.\n";
  test::Ran r = test::RunSplitgram("derive " + grammar + " -o " + (dir / "t.glb").string(), dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("t.cga:1:17"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("none.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "t.glb"));
}

ir::Value Call(const char* name, std::vector<ir::Value> args) {
  auto b = ir::FindBuiltin(name);
  EXPECT_TRUE(b.has_value()) << name;
  ir::EvalResult r = ir::ApplyBuiltin(*b, args.data(), args.size());
  EXPECT_TRUE(r.ok()) << name << ": " << r.error;
  return r.value;
}

ir::Value S(const char* s) { return ir::Value::String(s); }
ir::Value F(double x) { return ir::Value::Float(x); }

TEST(Builtins, StringsCountFindAndCut) {
  EXPECT_EQ(Call("count", {S("abcabca"), S("a")}).num, 3);
  EXPECT_EQ(Call("count", {S("aaaa"), S("aa")}).num, 2) << "not overlapping";
  EXPECT_EQ(Call("find", {S("a;b;c"), S(";")}).num, 1);
  EXPECT_EQ(Call("find", {S("a;b;c"), S(";"), F(1)}).num, 3);
  EXPECT_EQ(Call("find", {S("a;b;c"), S(";"), F(2)}).num, -1);
  EXPECT_EQ(Call("substring", {S("facade"), F(1), F(4)}).text(), "aca");
  EXPECT_EQ(Call("substring", {S("facade"), F(4), F(99)}).text(), "de");
  EXPECT_EQ(Call("replace", {S("a-b-c"), S("-"), S("+")}).text(), "a+b+c");
  EXPECT_EQ(Call("getPrefix", {S("wall_brick.jpg"), S("_")}).text(), "wall");
  EXPECT_EQ(Call("getSuffix", {S("assets/a/b.jpg"), S("/")}).text(), "b.jpg");
  EXPECT_EQ(Call("getRange", {S("x[12]y"), S("["), S("]")}).text(), "12");
  EXPECT_EQ(Call("findLast", {S("a/b/c"), S("/")}).num, 3);
}

TEST(Builtins, StringListsEndTheirItemsWithSemicolons) {
  EXPECT_EQ(Call("listSize", {S("a;b;c;")}).num, 3);
  EXPECT_EQ(Call("listSize", {S("a;b;c")}).num, 3) << "a last item without `;` counts";
  EXPECT_EQ(Call("listSize", {S("")}).num, 0);
  EXPECT_EQ(Call("listItem", {S("a;b;c;"), F(1)}).text(), "b");
  EXPECT_EQ(Call("listItem", {S("a;b;c;"), F(5)}).text(), "");
  EXPECT_EQ(Call("listIndex", {S("a;b;c;"), S("c")}).num, 2);
  EXPECT_EQ(Call("listIndex", {S("a;b;c;"), S("d")}).num, -1);
  EXPECT_EQ(Call("listAdd", {S("a;b;"), S("c")}).text(), "a;b;c;");
  EXPECT_EQ(Call("listRange", {S("a;b;c;d;"), F(1), F(3)}).text(), "b;c;");
  EXPECT_EQ(Call("listRemove", {S("a;b;a;"), S("a")}).text(), "b;");
  EXPECT_EQ(Call("listCount", {S("a;b;a;"), S("a")}).num, 2);
  EXPECT_EQ(Call("listFirst", {S("a;b;")}).text(), "a");
  EXPECT_EQ(Call("listLast", {S("a;b;")}).text(), "b");
  EXPECT_EQ(ir::ListPick("a;b;c;", 0.0), "a");
  EXPECT_EQ(ir::ListPick("a;b;c;", 0.999), "c");
}

TEST(Builtins, ColoursConvertBetweenHexRgbAndHsv) {
  EXPECT_EQ(Call("colorRGBToHex", {F(1), F(0.5), F(0)}).text(), "#ff8000");
  EXPECT_EQ(Call("colorHSVToHex", {F(0), F(1), F(1)}).text(), "#ff0000");
  EXPECT_EQ(Call("colorHSVToHex", {F(240), F(1), F(0.5)}).text(), "#000080");
  EXPECT_NEAR(Call("colorHexToH", {S("#00ff00")}).num, 120, 1e-9);
  EXPECT_NEAR(Call("colorHexToS", {S("#ff8080")}).num, 1 - 128.0 / 255, 1e-6);
  EXPECT_NEAR(Call("colorHexToV", {S("#808080")}).num, 128.0 / 255, 1e-6);
  EXPECT_TRUE(Call("isnan", {F(std::nan(""))}).truthy());
}

}  // namespace
}  // namespace sg

namespace sg {
namespace {

// docs/cga-coverage.md promises a golden test for every supported entry.
TEST(CgaCoverage, EverySupportedEntryHasAGoldenTest) {
  std::string all;
  for (const char* dir : {"/tests/golden", "/examples"}) {
    for (auto& e : fs::recursive_directory_iterator(std::string(SG_SOURCE_DIR) + dir)) {
      if (e.path().extension() == ".sg") all += test::ReadText(e.path()) + "\n";
    }
  }
  int checked = 0;
  for (const CgaEntry& e : CgaCoverage()) {
    if (e.kind == CgaKind::Keyword) continue;
    if (e.state != CgaState::Supported && e.state != CgaState::SupportedWithDifference) continue;
    std::string name = e.name, pattern;
    for (char c : name) pattern += std::string(std::isalnum(static_cast<unsigned char>(c)) ? "" : "\\") + c;
    if (e.kind == CgaKind::Operation || (e.kind == CgaKind::Function && name.find('.') == std::string::npos)) {
      pattern = "(^|[^\\w.])" + pattern + "\\s*\\(";
    } else {
      pattern = "(^|[^\\w.])" + pattern + "($|[^\\w])";
    }
    EXPECT_TRUE(std::regex_search(all, std::regex(pattern))) << e.name << " (" << NameOf(e.kind) << ") is "
                                                             << NameOf(e.state) << " but no golden test uses it";
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

}  // namespace
}  // namespace sg

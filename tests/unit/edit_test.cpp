// `splitgram edit`: each operation changes what the grammar derives, the
// output checks and is formatted, comments stay, and bad requests are errors
// that name what is wrong, with nothing written.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_support.h"

namespace sg {
namespace {

namespace fs = std::filesystem;

using test::Ran;

fs::path TestDir() { return test::FreshTestDir("edit"); }

Ran Splitgram(const std::string& args, const fs::path& dir) { return test::RunSplitgram(args, dir); }

// `derive --summary` of a grammar on its recorded start shape.
std::string Summary(const fs::path& grammar, const fs::path& dir) {
  Ran r = Splitgram("derive " + grammar.string() + " -o " + (dir / "out.glb").string() + " --summary", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  return r.out + r.err;
}

// `splitgram edit DIR/IN -o DIR/OUT FLAGS`.
Ran Edit(const fs::path& dir, const std::string& in, const std::string& out, const std::string& flags) {
  return Splitgram("edit " + (dir / in).string() + " -o " + (dir / out).string() + " " + flags, dir);
}

const char* kRow = R"(// A row of tiles.
@Range(min=0.5, max=4)
attr tile_height = 1

@StartRule
@StartScope(x=8, y=0, z=1)
Lot --> extrude(tile_height) [ Mass ] Slab.
Mass --> repeat(x, 4, 2) { 2 : Tile }
Tile --> Brick.
Other --> Stone.
)";

TEST(Edit, SetChangesAnAttrAndKeepsComments) {
  fs::path dir = TestDir();
  std::ofstream(dir / "row.sg") << kRow;
  Ran r = Edit(dir, "row.sg", "tall.sg", "--set tile_height=3");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("attr tile_height: 1 -> 3"), std::string::npos) << r.out;
  std::ifstream in(dir / "tall.sg");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("// A row of tiles."), std::string::npos);
  EXPECT_NE(text.str().find("attr tile_height = 3"), std::string::npos);
  EXPECT_NE(Summary(dir / "tall.sg", dir).find("bbox: 0 0 0 .. 8 3 1"), std::string::npos);
  EXPECT_EQ(Splitgram("fmt --check " + (dir / "tall.sg").string(), dir).code, 0);
  EXPECT_EQ(Splitgram("check " + (dir / "tall.sg").string(), dir).code, 0);
  // Outside its @Range: CityEngine keeps such a default with a warning, and
  // so do edit and the checker (W0113); the value is written.
  Ran out = Edit(dir, "row.sg", "huge.sg", "--set tile_height=9");
  EXPECT_EQ(out.code, 0) << out.err;
  EXPECT_NE(out.err.find("outside its @Range [0.5, 4]"), std::string::npos) << out.err;
  EXPECT_NE(test::ReadText(dir / "huge.sg").find("attr tile_height = 9"), std::string::npos);
  Ran checked = Splitgram("check " + (dir / "huge.sg").string(), dir);
  EXPECT_EQ(checked.code, 0);
  EXPECT_NE(checked.err.find("W0113"), std::string::npos) << checked.err;
}

TEST(Edit, ScopeRecordsANewStartShape) {
  fs::path dir = TestDir();
  std::ofstream(dir / "row.sg") << kRow;
  Ran r = Edit(dir, "row.sg", "wide.sg", "--scope 16x0x1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("start scope of Lot: 8x0x1 -> 16x0x1"), std::string::npos) << r.out;
  std::string s = Summary(dir / "wide.sg", dir);
  EXPECT_NE(s.find("bbox: 0 0 0 .. 16 1 1"), std::string::npos) << s;
}

const char* kMass = R"(// A block on a recorded lot.
@StartRule
@StartLot("0,4 6,4 6,0 0,0")
Lot --> extrude(3) Mass.
)";

// A grammar that records a lot (the massing form): --lot records another,
// and --scope stretches the recorded one to W x D (derive --scope does the
// same); a grammar that starts from a box refuses --lot.
TEST(Edit, LotRecordsANewFootprintAndScopeStretchesIt) {
  fs::path dir = TestDir();
  std::ofstream(dir / "mass.sg") << kMass;
  Ran r = Edit(dir, "mass.sg", "l.sg", "--lot \"0,0 10,0 10,2 4,2 4,7 0,7\"");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("start lot of Lot"), std::string::npos) << r.out;
  EXPECT_NE(Summary(dir / "l.sg", dir).find("bbox: 0 0 0 .. 10 3 7"), std::string::npos);
  EXPECT_EQ(Splitgram("fmt --check " + (dir / "l.sg").string(), dir).code, 0);
  r = Edit(dir, "mass.sg", "wide.sg", "--scope 9x1x5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Summary(dir / "wide.sg", dir).find("bbox: 0 0 0 .. 9 3 5"), std::string::npos);
  std::ofstream(dir / "row.sg") << kRow;
  r = Edit(dir, "row.sg", "no.sg", "--lot \"0,0 1,0 1,1\"");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("records no lot"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "no.sg"));
}

TEST(Edit, CountReplicatesAndJoinsARepeat) {
  fs::path dir = TestDir();
  std::ofstream(dir / "row.sg") << kRow;
  EXPECT_NE(Summary(dir / "row.sg", dir).find("terminal Brick: 4"), std::string::npos);
  Ran r = Edit(dir, "row.sg", "two.sg", "--count Tile=2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("the repeat of Tile in Mass: 4 -> 2"), std::string::npos) << r.out;
  EXPECT_NE(Summary(dir / "two.sg", dir).find("terminal Brick: 2"), std::string::npos);
  r = Edit(dir, "row.sg", "six.sg", "--count Tile=6");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Summary(dir / "six.sg", dir).find("terminal Brick: 6"), std::string::npos);
}

TEST(Edit, ReplaceCopiesOneRulesContentIntoAnother) {
  fs::path dir = TestDir();
  std::ofstream(dir / "row.sg") << kRow;
  Ran r = Edit(dir, "row.sg", "stone.sg", "--replace Tile=Other");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("rule Tile: its body replaced by Other's"), std::string::npos) << r.out;
  std::string s = Summary(dir / "stone.sg", dir);
  EXPECT_NE(s.find("terminal Stone: 4"), std::string::npos) << s;
  EXPECT_EQ(s.find("terminal Brick"), std::string::npos) << s;
}

TEST(Edit, BadRequestsAreErrorsAndWriteNothing) {
  fs::path dir = TestDir();
  std::ofstream(dir / "row.sg") << kRow;
  auto bad = [&](const std::string& flags, int code, const std::string& says) {
    fs::path out = dir / "out.sg";
    fs::remove(out);
    Ran r = Edit(dir, "row.sg", "out.sg", flags);
    EXPECT_EQ(r.code, code) << flags;
    EXPECT_NE(r.err.find(says), std::string::npos) << flags << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << flags;
  };
  bad("--set floors=3", 2, "no attr `floors` (attrs: tile_height)");
  bad("--set tile_height=tall", 2, "`tall` is not a number");
  bad("--set tile_height", 2, "must be NAME=VALUE");
  bad("--scope 10x10", 2, "must be WxHxD");
  bad("--count Window=3", 2, "no integer attr `Window` and no repeat()");
  bad("--count Tile=2.5", 2, "not a whole number");
  bad("--replace Tile=Nothing", 2, "no rule `Nothing`");
  bad("", 2, "nothing to change");
  Ran missing = Edit(dir, "none.sg", "t.sg", "--set h=1");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("none.sg"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace sg

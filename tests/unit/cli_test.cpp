// The `splitgram` binary as a pipeline sees it: exit codes, messages that name
// the file and position, and no output file left behind on failure.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/cityjson_structure.h"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun Splitgram(const std::string& args) {
  // ctest runs tests in parallel processes: each test captures into its own files.
  fs::path dir = fs::path(testing::TempDir()) / "cli" / testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::create_directories(dir);
  std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  std::string cmd = std::string(SG_BINARY) + " " + args + " >" + out + " 2>" + err;
  int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::string Write(const std::string& name, const std::string& text) {
  fs::path dir = fs::path(testing::TempDir()) / "cli" / testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::create_directories(dir);
  fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(Cli, CheckReportsEveryErrorWithLineAndColumnAndExits1) {
  std::string f = Write("bad.sg", "Lot --> extrude(hieght) Foo(1)\n\nA --> split(w) { 1 : B. }\n");
  CliRun r = Splitgram("check " + f);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad.sg:1:17: error: undefined name `hieght` [E0203]"), std::string::npos) << r.err;
  // A shape no rule matches is a leaf, as in CityEngine: a warning.
  EXPECT_NE(r.err.find("bad.sg:1:25: warning: no rule `Foo` takes 1 argument, so it becomes a leaf, as in CityEngine"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("bad.sg:3:13: error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("  Lot --> extrude(hieght) Foo(1)\n                  ^^^^^^"), std::string::npos) << r.err;
}

TEST(Cli, JsonDiagnosticsForTools) {
  std::string f = Write("bad_json.sg", "Lot --> extrude(hieght) X.\n");
  CliRun r = Splitgram("check --diagnostics=json " + f);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("\"code\": \"E0203\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"line\": 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"column\": 17"), std::string::npos) << r.out;
}

TEST(Cli, MissingFileIsAnIoErrorNamingTheFile) {
  CliRun r = Splitgram("check /nonexistent/house.sg");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent/house.sg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
}

TEST(Cli, DeriveWritesTheRequestedFormat) {
  std::string f = Write("box.sg", "attr h = 3\nLot --> extrude(h) Mass.\n");
  for (const char* ext : {"glb", "gltf", "obj", "ply"}) {
    std::string out = (fs::path(testing::TempDir()) / (std::string("box.") + ext)).string();
    fs::remove(out);
    CliRun r = Splitgram("derive " + f + " -o " + out + " --attr h=7 --lot \"0,0 4,0 4,4 0,4\"");
    EXPECT_EQ(r.code, 0) << ext << ": " << r.err;
    EXPECT_TRUE(fs::exists(out)) << ext;
    EXPECT_GT(fs::file_size(out), 100u) << ext;
  }
}

TEST(Cli, AFailedDeriveLeavesNoOutputFile) {
  std::string f = Write("runaway.sg", "Lot --> Grow\nGrow --> t(0, 1, 0) Grow\n");
  std::string out = (fs::path(testing::TempDir()) / "runaway.glb").string();
  fs::remove(out);
  CliRun r = Splitgram("derive " + f + " -o " + out + " --max-depth 100");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--max-depth"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  for (auto& e : fs::directory_iterator(testing::TempDir())) {
    EXPECT_EQ(e.path().filename().string().find("runaway.glb.tmp"), std::string::npos) << "temporary file left";
  }
}

TEST(Cli, UsageErrorsExit2) {
  std::string f = Write("ok.sg", "attr h = 3\nLot --> extrude(h) Mass.\n");
  EXPECT_EQ(Splitgram("derive " + f + " -o out.xyz").code, 2);
  EXPECT_EQ(Splitgram("derive " + f + " -o out.glb --attr nope=1").code, 2);
  EXPECT_EQ(Splitgram("derive " + f + " -o out.glb --attr h=abc").code, 2);
  EXPECT_EQ(Splitgram("derive " + f + " -o out.glb --lot \"0,0 1,1\"").code, 2);
  EXPECT_EQ(Splitgram("frobnicate").code, 2);
  CliRun v = Splitgram("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("splitgram"), std::string::npos);
}

TEST(Cli, FmtRewritesChecksAndRefusesBrokenFiles) {
  std::string f = Write("messy.sg", "attr  h=3\nLot-->extrude( h )Mass.   // keep me\n");
  CliRun check = Splitgram("fmt --check " + f);
  EXPECT_EQ(check.code, 1);
  EXPECT_NE(check.out.find("+    2: Lot --> extrude(h) Mass.  // keep me"), std::string::npos) << check.out;
  CliRun fix = Splitgram("fmt " + f);
  EXPECT_EQ(fix.code, 0) << fix.err;
  std::ifstream in(f);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "attr h = 3\nLot --> extrude(h) Mass.  // keep me\n");
  EXPECT_EQ(Splitgram("fmt --check " + f).code, 0);
  std::string broken = Write("broken.sg", "Lot --> extrude(3\n");
  CliRun bad = Splitgram("fmt " + broken);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("broken.sg:"), std::string::npos) << bad.err;
  std::ifstream again(broken);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(again)), {}), "Lot --> extrude(3\n") << "left alone";
}

TEST(Cli, DumpIrIsStable) {
  std::string f = Write("dump.sg", "attr h = 3\nLot --> extrude(h * 2) split(y) { ~1 : F. }*\n");
  CliRun a = Splitgram("dump --ir " + f);
  CliRun b = Splitgram("dump --ir " + f);
  EXPECT_EQ(a.code, 0);
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out.find("rule #0 Lot() start"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("extrude(mul(%0, 2))"), std::string::npos) << a.out;
  CliRun ast = Splitgram("dump --ast " + f);
  EXPECT_NE(ast.out.find("rule Lot"), std::string::npos) << ast.out;
}

TEST(Cli, DerivingTwiceGivesByteIdenticalFiles) {
  std::string grammar = std::string(SG_SOURCE_DIR) + "/examples/office_tower.sg";
  std::string a = (fs::path(testing::TempDir()) / "twice_a.glb").string();
  std::string b = (fs::path(testing::TempDir()) / "twice_b.glb").string();
  ASSERT_EQ(Splitgram("derive " + grammar + " -o " + a + " --threads 1").code, 0);
  ASSERT_EQ(Splitgram("derive " + grammar + " -o " + b).code, 0);
  std::ifstream ia(a, std::ios::binary), ib(b, std::ios::binary);
  std::string sa((std::istreambuf_iterator<char>(ia)), {}), sb((std::istreambuf_iterator<char>(ib)), {});
  EXPECT_GT(sa.size(), 10000u);
  EXPECT_TRUE(sa == sb);
}

TEST(Cli, GeoJsonLotsDeriveEveryFeature) {
  std::string grammar = std::string(SG_SOURCE_DIR) + "/examples/row_houses.sg";
  std::string lots = std::string(SG_SOURCE_DIR) + "/examples/row_houses.geojson";
  std::string out = (fs::path(testing::TempDir()) / "row.obj").string();
  CliRun r = Splitgram("derive " + grammar + " --lots " + lots + " -o " + out + " --summary");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("(6 lots)"), std::string::npos) << r.err;
  CliRun bad = Splitgram("derive " + grammar + " --lots " + Write("bad.geojson", "{\"type\": 3") + " -o " + out);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("not valid JSON"), std::string::npos) << bad.err;
}

}  // namespace

namespace city_cli {

// The bundled city block (examples/cities, 15 of the Rotterdam subset's
// buildings): extract writes a library whose derivation, as CityJSON, has the
// block's 15 buildings with LoD2 semantics and passes the structure checks;
// its round trip passes the per-building gate.
TEST(CliCity, TheBundledBlockBecomesALibraryAndCityJsonAgain) {
  fs::path dir = fs::path(testing::TempDir()) / "cli" / "city_block";
  fs::remove_all(dir);
  std::string block = std::string(SG_SOURCE_DIR) + "/examples/cities/delfshaven_block.city.json";
  CliRun e = Splitgram("extract " + block + " -o " + (dir / "lib").string());
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("15 buildings"), std::string::npos) << e.out;
  for (const char* f : {"city.sg", "flat.sg", "lots.geojson", "footprints.geojson", "report.json"}) {
    EXPECT_TRUE(fs::exists(dir / "lib" / f)) << f;
  }
  CliRun c = Splitgram("check " + (dir / "lib" / "city.sg").string());
  EXPECT_EQ(c.code, 0) << c.err;
  // Written in the canonical style, as `fmt` would.
  CliRun f = Splitgram("fmt --check " + (dir / "lib" / "city.sg").string() + " " + (dir / "lib" / "flat.sg").string());
  EXPECT_EQ(f.code, 0) << f.out << f.err;
  std::string out = (dir / "block.city.json").string();
  CliRun d = Splitgram("derive " + (dir / "lib" / "city.sg").string() + " --lots " + (dir / "lib" / "lots.geojson").string() +
                       " -o " + out);
  ASSERT_EQ(d.code, 0) << d.err;
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(sg::test::CityJsonProblems(ss.str()), std::vector<std::string>{});
  nlohmann::json doc = nlohmann::json::parse(ss.str());
  EXPECT_EQ(doc["CityObjects"].size(), 15u);
  // The real-world frame comes back: the block lies near Delfshaven's origin.
  EXPECT_EQ(doc["transform"]["translate"][0].get<double>(), 90409.32);
  CliRun r = Splitgram("roundtrip " + block + " --max-hausdorff 1%");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("buildings: 15 of 15 within 1 %"), std::string::npos) << r.out;
}

}  // namespace city_cli

// A scan of a grammar's building, its segmentation and completion, and the
// comparisons: completion keeps every input point (the scan to the completed
// cloud is 0 everywhere) and its points lie on the building.
TEST(CliPoints, SampleSegmentCompleteCompareRender) {
  fs::path dir = fs::path(testing::TempDir()) / "cli_points";
  fs::create_directories(dir);
  std::string scan = (dir / "scan.ply").string(), done = (dir / "done.ply").string(), seg = (dir / "seg.ply").string();
  std::string house = std::string(SG_SOURCE_DIR) + "/examples/house_gable.sg";
  CliRun r = Splitgram("sample " + house + " -o " + scan + " --points 40000 --holes 0.2 --noise 0.001");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("removed in"), std::string::npos) << r.out;
  r = Splitgram("segment " + scan + " -o " + seg + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["components"].get<int>(), 3);
  EXPECT_TRUE(j["normals_estimated"].get<bool>());
  r = Splitgram("complete " + scan + " -o " + done + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["completion"]["hole_points"].get<int>(), 0);
  r = Splitgram("compare " + scan + " " + done + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["a_to_b"]["max"].get<double>(), 0.0);
  r = Splitgram("compare " + done + " " + house + " --json");  // cloud to mesh
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["a_to_b"]["p99"].get<double>(), 0.01 * j["diagonal"].get<double>());
  r = Splitgram("render " + done + " -o " + (dir / "done.png").string() + " --points-up y --size 200x150");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "done.png"));
  r = Splitgram("render " + done + " -o " + (dir / "x.png").string() + " --points-by nothing");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no per-point attribute `nothing`"), std::string::npos) << r.err;
}

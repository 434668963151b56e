// The library gate (`splitgram roundtrip` over many models): a manifest with
// passing, failing and unreadable models, a regression caught by a baseline
// while under the thresholds, a report whose order does not depend on
// --jobs, and bad manifests, each an error naming the key.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "bench/pane_facade.h"
#include "runtime/interp/assets.h"
#include "test_support.h"

namespace sg {
namespace {

namespace fs = std::filesystem;

using GateRun = test::Ran;
using test::ReadText;

fs::path TestDir() { return test::FreshTestDir("gate"); }

GateRun Gate(const std::string& args, const fs::path& dir) { return test::RunSplitgram("roundtrip " + args, dir); }

// A box x0..x1 by 1 by 1 as an OBJ file.
void WriteBox(const fs::path& path, double x0, double x1) {
  IndexedMesh m;
  m.part_names = {"box"};
  pane_facade_detail::Box(m, x0, x1, 0, 1, 0, 1);
  fs::create_directories(path.parent_path());
  std::ofstream(path) << ObjText(m);
}

// A grammar that extrudes a 1 x 1 lot by `height`: the unit box at height 1.
void WriteExtrusion(const fs::path& path, double height) {
  std::ofstream(path) << "@StartRule\n@StartScope(x=1, y=0, z=1)\nLot --> extrude(" << height << ") Mass.\n";
}

TEST(RoundtripLibrary, AManifestWithPassingFailingAndUnreadableModels) {
  fs::path dir = TestDir();
  WriteBox(dir / "box.obj", 0, 1);
  WriteBox(dir / "bar.obj", 0, 3);
  std::ofstream(dir / "broken.obj") << "this is not a mesh\n";
  WriteExtrusion(dir / "tall.sg", 1.5);
  std::ofstream(dir / "gate.json") << R"({
    "about": "three models",
    "defaults": {"max_chamfer": "0.2%", "max_hausdorff": "1%"},
    "cases": [
      {"model": "box.obj"},
      {"name": "box as a tall extrusion", "model": "box.obj", "grammar": "tall.sg"},
      {"model": "broken.obj"},
      {"model": "bar.obj", "params": {"geo": 0.1}, "check_idempotent": true}
    ]})";
  GateRun r = Gate("--manifest " + (dir / "gate.json").string() + " --json --junit " + (dir / "gate.xml").string() +
                   " --summary-md " + (dir / "gate.md").string() + " --artifacts " + (dir / "heat").string(),
               dir);
  ASSERT_EQ(r.code, 1) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["cases"].size(), 4u);
  EXPECT_EQ(j["cases"][0]["name"], "box.obj");
  EXPECT_EQ(j["cases"][0]["status"], "pass");
  EXPECT_EQ(j["cases"][1]["status"], "fail");
  EXPECT_NE(j["cases"][1]["message"].get<std::string>().find("hausdorff"), std::string::npos) << j["cases"][1]["message"];
  EXPECT_NE(j["cases"][1]["message"].get<std::string>().find("worst part"), std::string::npos) << j["cases"][1]["message"];
  EXPECT_EQ(j["cases"][2]["status"], "error");
  EXPECT_EQ(j["cases"][3]["status"], "pass");
  EXPECT_EQ(j["passed"], 2);
  EXPECT_EQ(j["failed"], 2);
  std::string xml = ReadText(dir / "gate.xml");
  EXPECT_NE(xml.find("tests=\"4\" failures=\"1\" errors=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("name=\"box as a tall extrusion\""), std::string::npos);
  EXPECT_NE(xml.find("hausdorff 0.5 (28.8675% of the diagonal) against the limit"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<error message=\"error: cannot read"), std::string::npos) << xml;
  std::string md = ReadText(dir / "gate.md");
  EXPECT_NE(md.find("2 of 4 models pass"), std::string::npos) << md;
  EXPECT_NE(md.find("| `box as a tall extrusion` | **FAIL** |"), std::string::npos) << md;
  // A heat map for the failing model only.
  EXPECT_TRUE(fs::exists(dir / "heat" / "box_as_a_tall_extrusion.png"));
  EXPECT_FALSE(fs::exists(dir / "heat" / "box.obj.png"));
}

TEST(RoundtripLibrary, ABaselineCatchesARegressionUnderTheThresholds) {
  fs::path dir = TestDir();
  WriteBox(dir / "box.obj", 0, 1);
  WriteExtrusion(dir / "box.sg", 1);
  std::ofstream(dir / "gate.toml") << "[defaults]\nmax_hausdorff = \"1%\"\n\n[[cases]]\nname = \"box\"\nmodel = \"box.obj\"\n"
                                       "grammar = \"box.sg\"\n";
  std::string manifest = "--manifest " + (dir / "gate.toml").string() + " --baseline " + (dir / "baseline.json").string();
  GateRun first = Gate(manifest + " --update-baseline", dir);
  ASSERT_EQ(first.code, 0) << first.out << first.err;
  nlohmann::json b = nlohmann::json::parse(ReadText(dir / "baseline.json"));
  ASSERT_TRUE(b["models"].contains("box"));
  EXPECT_LT(b["models"]["box"]["hausdorff"].get<double>(), 1e-5);
  EXPECT_EQ(Gate(manifest, dir).code, 0) << "the same grammar is no regression";
  // 4 mm taller: 0.23 % of the diagonal, under the 1 % threshold, but worse than the baseline.
  WriteExtrusion(dir / "box.sg", 1.004);
  GateRun worse = Gate(manifest, dir);
  EXPECT_EQ(worse.code, 1) << worse.out;
  EXPECT_NE(worse.out.find("regression: hausdorff"), std::string::npos) << worse.out;
  GateRun plain = Gate("--manifest " + (dir / "gate.toml").string(), dir);
  EXPECT_EQ(plain.code, 0) << "without the baseline it passes: " << plain.out << plain.err;
  // Against a baseline of the 4 mm error: a smaller error passes, one within
  // the relative tolerance (10 %) passes, 6 mm (+50 %) fails.
  ASSERT_EQ(Gate(manifest + " --update-baseline", dir).code, 0);
  WriteExtrusion(dir / "box.sg", 1.002);
  EXPECT_EQ(Gate(manifest, dir).code, 0) << "better than the baseline";
  WriteExtrusion(dir / "box.sg", 1.0042);
  EXPECT_EQ(Gate(manifest, dir).code, 0) << "5 % worse, within 10 %";
  WriteExtrusion(dir / "box.sg", 1.006);
  EXPECT_EQ(Gate(manifest, dir).code, 1) << "50 % worse";
  EXPECT_EQ(Gate(manifest + " --max-regression 60%", dir).code, 0) << "within a looser tolerance";
}

TEST(RoundtripLibrary, TheReportsOrderDoesNotDependOnJobs) {
  fs::path dir = TestDir();
  WriteBox(dir / "lib" / "d.obj", 0, 4);
  WriteBox(dir / "lib" / "a.obj", 0, 1);
  WriteBox(dir / "lib" / "sub" / "c.obj", 0, 3);
  WriteBox(dir / "lib" / "b.obj", 0, 2);
  std::ofstream(dir / "lib" / "notes.txt") << "not a model\n";
  std::string args = (dir / "lib").string() + " --max-hausdorff 1% --json --junit " + (dir / "junit.xml").string();
  GateRun one = Gate(args + " --jobs 1", dir);
  ASSERT_EQ(one.code, 0) << one.err;
  std::string junit_one = ReadText(dir / "junit.xml");
  GateRun three = Gate(args + " --jobs 3", dir);
  ASSERT_EQ(three.code, 0) << three.err;
  EXPECT_EQ(one.out, three.out);
  EXPECT_EQ(junit_one, ReadText(dir / "junit.xml"));
  nlohmann::json j = nlohmann::json::parse(one.out);
  ASSERT_EQ(j["cases"].size(), 4u) << "notes.txt is not a model";
  EXPECT_EQ(j["cases"][0]["name"], "a.obj");
  EXPECT_EQ(j["cases"][3]["name"], "sub/c.obj");
}

// A model whose check runs over --model-seconds is stopped and fails its own
// case; the run goes on and ends.
TEST(RoundtripLibrary, AModelOverItsTimeIsStoppedAndFails) {
  fs::path dir = TestDir();
  WriteBox(dir / "lib" / "a.obj", 0, 1);
  WriteBox(dir / "lib" / "b.obj", 0, 2);
  GateRun r = Gate((dir / "lib").string() + " --model-seconds 0.001 --jobs 2", dir);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("ERROR a.obj"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stopped after 0.001 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("roundtrip: 0 passed, 2 failed"), std::string::npos) << r.out;
}

TEST(RoundtripLibrary, ABadManifestIsAnErrorNamingTheKey) {
  fs::path dir = TestDir();
  WriteBox(dir / "box.obj", 0, 1);
  auto bad = [&](const std::string& text, const std::string& expected, const std::string& ext = ".json") {
    fs::path m = dir / ("m" + ext);
    std::ofstream(m) << text;
    GateRun r = Gate("--manifest " + m.string(), dir);
    EXPECT_EQ(r.code, 2) << text;
    EXPECT_NE(r.err.find(expected), std::string::npos) << "for " << text << ":\n" << r.err;
  };
  bad(R"({"cases": [{"model": "box.obj", "max_hausdorf": "1%"}]})", "`cases[0]` has an unknown key `max_hausdorf`");
  bad(R"({"cases": [{"model": "box.obj", "check_idempotent": "yes"}]})", "`cases[0].check_idempotent` must be true or false");
  bad(R"({"cases": [{"model": "box.obj", "params": {"geo": "loose"}}]})", "`cases[0].params.geo` must be a number");
  bad(R"({"cases": [{"grammar": "box.sg"}]})", "`cases[0]` has no `model`");
  bad(R"({"defaults": {"model": "box.obj"}, "cases": [{"model": "box.obj"}]})", "`defaults` has an unknown key `model`");
  bad(R"({"case": []})", "unknown key `case`");
  bad(R"({"cases": []})", "`cases` must be a non-empty array");
  bad(R"({"cases": [{"model": "box.obj"}, {"model": "box.obj"}]})", "is used twice");
  bad("{\"cases\": [", "does not parse");
  bad("[[cases]]\nmodel = 1\n", "`cases[0].model` must be a non-empty string", ".toml");
  bad("[[cases]\n", "does not parse", ".toml");
  GateRun missing = Gate("--manifest " + (dir / "none.json").string(), dir);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;
  // A model that does not exist is its own failing case, not an error of the run.
  std::ofstream(dir / "gone.json") << R"({"cases": [{"model": "box.obj"}, {"model": "gone.obj"}]})";
  GateRun gone = Gate("--manifest " + (dir / "gone.json").string(), dir);
  EXPECT_EQ(gone.code, 1) << gone.err;
  EXPECT_NE(gone.out.find("ERROR gone.obj"), std::string::npos) << gone.out;
  EXPECT_NE(gone.out.find("roundtrip: 1 passed, 1 failed"), std::string::npos) << gone.out;
}

}  // namespace
}  // namespace sg

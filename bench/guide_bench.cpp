// Guided extraction (issue #6): for a few models and targets, the search
// strategies side by side, each measured in this run: BOBYQA alone from the
// default Θ, the coarse quasi-random stage alone, the coarse stage followed by
// BOBYQA restarts, and that followed by coordinate scans (what
// `extract --target` does). Prints Φ reached, evaluations, seconds per
// evaluation and total time.
//
//   guide_bench [MODEL TARGET]...   (default: the office tower and ../shared/data)
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "compiler/check/check.h"
#include "extractor/guide.h"
#include "runtime/export/export.h"
#include "runtime/interp/derive.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::vector<std::pair<std::string, std::string>> cases;
  for (int i = 1; i + 1 < argc; i += 2) cases.push_back({argv[i], argv[i + 1]});
  fs::path tmp = fs::temp_directory_path() / fmt::format("guide_bench_{}", ::getpid());
  fs::create_directories(tmp);
  if (cases.empty()) {
    sg::DiagnosticEngine diags;
    sg::Compilation c = sg::CompileFile(std::string(SG_SOURCE_DIR) + "/examples/office_tower.sg", diags);
    sg::StartShape lot;
    lot.footprint = {{0, 0, 0}, {30, 0, 0}, {30, 0, 20}, {0, 0, 20}};
    sg::DeriveResult r = sg::Derive(*c.program, {lot}, {});
    std::string path = (tmp / "office_tower.glb").string(), error;
    sg::WriteMesh(r.mesh, path, sg::MeshFormat::Glb, error);
    cases.push_back({path, "alphabet=11,nonterminals=2,repetitions=10.4,components=1493"});
    cases.push_back({path, "alphabet=6,repetitions=14"});
    fs::path data = fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data" / "meshes";
    if (fs::exists(data)) {
      cases.push_back({(data / "easy3d_house.obj").string(), "alphabet=40,nonterminals=20,repetitions=3,components=250"});
      cases.push_back({(data / "easy3d_building.off").string(), "alphabet=30,components=60"});
    } else {
      fmt::print("(../shared/data not found: the real models are skipped)\n");
    }
  }
  fmt::print("{:<22} {:<58} {:<28} {:>7} {:>6} {:>8} {:>8}\n", "model", "target", "strategy", "phi", "evals", "ms/eval",
             "total s");
  for (const auto& [path, target_text] : cases) {
    sg::extract::Model m;
    std::string error;
    sg::extract::Target t;
    if (!sg::extract::LoadModel(path, {}, m, error) || !sg::extract::ParseTarget(target_text, t, error)) {
      fmt::print(stderr, "{}: {}\n", path, error);
      return 1;
    }
    for (int mode = 0; mode < 4; ++mode) {
      sg::extract::GuideOptions o;
      o.scans = mode == 3;
      if (mode == 0) {
        o.coarse = 0;
        o.restarts = 1;
      } else if (mode == 1) {
        o.restarts = 0;
      }
      sg::extract::GuideResult g = sg::extract::Guide(m, t, sg::extract::Params(), o);
      const char* names[] = {"BOBYQA from the defaults", "coarse stage only", "coarse + BOBYQA restarts",
                             "coarse + BOBYQA + scans"};
      const char* name = names[mode];
      fmt::print("{:<22} {:<58} {:<28} {:>7.4f} {:>6} {:>8.1f} {:>8.2f}\n", fs::path(path).filename().string(), target_text,
                 name, g.phi, g.evaluations, 1e3 * g.seconds / std::max(1, g.evaluations), g.seconds);
      std::fflush(stdout);
    }
  }
  fs::remove_all(tmp);
  return 0;
}

// Extraction benchmark of issue #4.
//
//  1. The real models of ../shared/data/meshes, above all the ~19 k triangle
//     scan easy3d_building.off (target: under 5 s): median over runs of each
//     stage and of the whole extraction (read, S, D, write, E, which
//     derives the written grammar, and the massing step, which derives,
//     compares and extracts again the massing form when one is found).
//  2. Scaling: the office tower of examples/ derived at growing sizes (more
//     floors, longer facades) from about 2 k to 500 k triangles, each size
//     extracted; prints seconds, microseconds per triangle and the ratio of
//     the time to n log n against the smallest size, all measured in this run.
//
//   extract_bench [--runs N] [--max-triangles N]
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "compiler/check/check.h"
#include "driver/lots.h"
#include "extractor/extract.h"
#include "runtime/export/export.h"
#include "runtime/interp/derive.h"

namespace {

namespace fs = std::filesystem;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct Timing {
  size_t triangles = 0, components = 0;
  std::vector<double> total;
  std::vector<std::vector<double>> stages;
  std::vector<std::string> names;
};

bool Measure(const std::string& model, int runs, const fs::path& out, Timing& t) {
  for (int r = 0; r < runs; ++r) {
    sg::extract::Extraction e;
    sg::extract::ExtractOptions o;
    std::string error;
    auto t0 = std::chrono::steady_clock::now();
    if (!sg::extract::Extract(model, out.string(), o, e, error)) {
      fmt::print(stderr, "extract {}: {}\n", model, error);
      return false;
    }
    t.total.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    t.triangles = e.model.triangles.size();
    t.components = e.segmentation.components.size();
    if (t.stages.empty()) {
      t.stages.resize(e.stages.size());
      for (const auto& s : e.stages) t.names.push_back(s.stage);
    }
    for (size_t i = 0; i < e.stages.size() && i < t.stages.size(); ++i) t.stages[i].push_back(e.stages[i].seconds);
  }
  return true;
}

std::string StageColumns(const Timing& t) {
  std::string s;
  for (size_t i = 0; i < t.names.size(); ++i) s += fmt::format(" {:>9.3f}", Median(t.stages[i]));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  size_t max_triangles = 600000;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0) runs = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--max-triangles") == 0) max_triangles = std::strtoull(argv[++i], nullptr, 10);
  }
  fs::path tmp = fs::temp_directory_path() / fmt::format("extract_bench_{}", ::getpid());
  fs::create_directories(tmp);
  fmt::print("extraction, median of {} runs (seconds)\n", runs);
  fmt::print("{:<22} {:>9} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "model", "triangles", "components", "read",
             "segment", "discover", "write", "evaluate", "massing", "total");
  fs::path data = fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data" / "meshes";
  if (!fs::exists(data)) fmt::print("(../shared/data/meshes not found: real models skipped)\n");
  for (const char* name : {"easy3d_building.off", "easy3d_house.obj", "fzk_haus.glb"}) {
    if (!fs::exists(data / name)) continue;
    Timing t;
    if (!Measure((data / name).string(), runs, tmp / "real", t)) return 1;
    fmt::print("{:<22} {:>9} {:>10}{} {:>9.3f}\n", name, t.triangles, t.components, StageColumns(t), Median(t.total));
    std::fflush(stdout);
  }
  // Scaling: the office tower at growing sizes.
  sg::DiagnosticEngine diags;
  sg::Compilation c = sg::CompileFile(std::string(SG_SOURCE_DIR) + "/examples/office_tower.sg", diags);
  if (diags.has_errors()) {
    fmt::print(stderr, "examples/office_tower.sg does not compile\n");
    return 1;
  }
  struct Size {
    int floors;
    double width, depth;
  };
  const Size sizes[] = {{4, 15, 9}, {8, 24, 15}, {14, 30, 20}, {24, 60, 39}, {40, 90, 60}, {60, 150, 96}, {80, 240, 150}};
  fmt::print("\nscaling: examples/office_tower.sg derived at growing sizes, then extracted (median of {} runs)\n", runs);
  fmt::print("{:>6} {:>8} {:>9} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>9}\n", "floors", "lot",
             "triangles", "components", "read", "segment", "discover", "write", "evaluate", "massing", "total", "us/tri",
             "slope", "S+D slope");
  double prev_n = 0, prev_t = 0, prev_sd = 0;
  std::vector<double> slopes;
  for (const Size& s : sizes) {
    sg::StartShape lot;
    lot.footprint = {{0, 0, 0}, {s.width, 0, 0}, {s.width, 0, -s.depth}, {0, 0, -s.depth}};
    lot.attrs = {{"floors", sg::ir::Value::Float(s.floors)}};
    sg::DeriveResult r = sg::Derive(*c.program, {lot}, {});
    if (!r.ok()) {
      fmt::print(stderr, "derivation failed\n");
      return 1;
    }
    if (r.mesh.triangle_count() > max_triangles) break;
    std::string path = (tmp / fmt::format("tower_{}.glb", s.floors)).string(), error;
    if (!sg::WriteMesh(r.mesh, path, sg::MeshFormat::Glb, error)) {
      fmt::print(stderr, "{}\n", error);
      return 1;
    }
    Timing t;
    if (!Measure(path, runs, tmp / "scale", t)) return 1;
    // Local log-log slope against the previous size: 1 is linear, n log n
    // is a little above 1, n^2 is 2.
    double n = static_cast<double>(t.triangles), total = Median(t.total);
    double sd = Median(t.stages[1]) + Median(t.stages[2]);
    std::string slope = "", sd_slope = "";
    if (prev_n > 0) {
      double k = std::log(total / prev_t) / std::log(n / prev_n);
      slopes.push_back(k);
      slope = fmt::format("{:.2f}", k);
      sd_slope = fmt::format("{:.2f}", std::log(sd / prev_sd) / std::log(n / prev_n));
    }
    prev_n = n;
    prev_t = total;
    prev_sd = sd;
    fmt::print("{:>6} {:>8} {:>9} {:>10}{} {:>9.3f} {:>8.2f} {:>8} {:>9}\n", s.floors, fmt::format("{}x{}", s.width, s.depth),
               t.triangles, t.components, StageColumns(t), total, 1e6 * total / n, slope, sd_slope);
    std::fflush(stdout);
  }
  if (!slopes.empty()) {
    fmt::print("median log-log slope of the total time against triangles: {:.2f} (1 = linear)\n", Median(slopes));
  }
  fs::remove_all(tmp);
  return 0;
}

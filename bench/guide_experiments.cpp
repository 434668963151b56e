// The experiments of issue #6 (the paper's sections 3, 5.2 and 6.3), each
// printing its table from measurements taken in this run:
//
//   guide_experiments figure7
//       Targets change the grammar: on the 2 x 2-pane facade of
//       bench/pane_facade.h, three targets and the decomposition each gives.
//   guide_experiments noise [--rho R] [--evaluations N] [--seeds S] [--flightgear] [MODEL...]
//       Robustness to noise: Γ of the clean model's default extraction, with
//       its pattern count, is the target Γ*; every vertex is displaced by up
//       to rho = 0.1 % and 1 % of the diagonal (3 seeds each), and the noisy
//       model is extracted with the default Θ (unguided) and guided towards
//       Γ* with 400 and 1000 evaluations; a run keeps its patterns when its
//       repetitions and pattern count are within 10 % of the clean model's.
//       Default models: the office tower derived from examples/ and
//       ../shared/data/meshes/easy3d_house.obj; --flightgear adds the
//       flightgear/ models with at least 20 components.
//   guide_experiments sweep MODEL OUT.csv
//       Γ' against Γ* for targets of alphabet and of components (one value
//       at a time) from a third of the smallest value 64 samples of Θ reach to
//       twice the largest, as CSV for bench/plot_sweep.py.
//
// bench/guide_experiments.sh runs all three and draws the sweep plot.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bench/pane_facade.h"
#include "compiler/check/check.h"
#include "extractor/guide.h"
#include "runtime/export/export.h"
#include "runtime/interp/derive.h"

namespace fs = std::filesystem;
using namespace sg;

namespace {

// What "within ε" means in the noise table: Φ, the weighted mean relative
// error of the four values, at most 5 %.
constexpr double kEpsilon = 0.05;

std::string Short(const extract::GrammarValues& g) {
  return fmt::format("{:g}/{:g}/{:.2f}/{:g}/{}", g.alphabet, g.nonterminals, g.repetitions, g.components, g.patterns);
}

// Γ* with the count of patterns: a noisy model must keep its repetitions in
// as many patterns as the clean one, not in a few long ones.
extract::Target TargetOf(const extract::GrammarValues& g) {
  extract::Target t;
  t.value = {g.alphabet, g.nonterminals, g.repetitions, g.components, static_cast<double>(g.patterns)};
  return t;
}

// Within 10 % of the clean model's repetitions and pattern count (issue #15's measure).
bool KeepsPatterns(const extract::GrammarValues& g, const extract::GrammarValues& clean) {
  auto near = [](double a, double b) { return std::fabs(a - b) <= 0.1 * std::max(b, 1.0); };
  return near(g.repetitions, clean.repetitions) && near(static_cast<double>(g.patterns), static_cast<double>(clean.patterns));
}

bool Load(const std::string& path, extract::Model& m) {
  std::string error;
  if (!extract::LoadModel(path, {}, m, error)) {
    fmt::print(stderr, "{}: {}\n", path, error);
    return false;
  }
  return true;
}

int Figure7() {
  extract::Model m;
  std::string error;
  if (!extract::BuildModel(MakePaneFacade({}), extract::UpAxis::Y, m, error)) {
    fmt::print(stderr, "{}\n", error);
    return 1;
  }
  fmt::print("Figure 7: the 2 x 2-pane facade ({} triangles: 3 floors x 3 double windows)\n", m.triangles.size());
  fmt::print("{:<32} {:<22} {:<8} {:<28} {:>6} {:>7}  {}\n", "target", "reached a/n/r/c", "phi", "decomposition", "evals",
             "s", "weld");
  auto row = [&](const std::string& label, const extract::Params& p, const extract::GrammarValues& g, double phi,
                 int evals, double seconds) {
    std::string why;
    PaneDecomposition d = ClassifyPaneFacade(m, p, why);
    fmt::print("{:<32} {:<22} {:<8.4f} {:<28} {:>6} {:>7.2f}  {:g}\n", label, Short(g), phi, PaneDecompositionName(d),
               evals, seconds, p[extract::ParamId::Weld]);
  };
  {
    extract::Params defaults;
    extract::Segmentation s = extract::Segment(m, defaults);
    extract::GrammarValues g = extract::Approximate(m, extract::Discover(m, s, defaults), defaults);
    row("(default Θ, no target)", defaults, g, 0, 1, 0);
  }
  for (const char* text : {"components=90,nonterminals=2", "components=20,repetitions=3", "components=10,repetitions=3"}) {
    extract::Target t;
    extract::ParseTarget(text, t, error);
    extract::GuideResult g = extract::Guide(m, t, extract::Params(), {});
    row(text, g.params, g.reached, g.phi, g.evaluations, g.seconds);
  }
  return 0;
}

// The flightgear/ models of ../shared/data with at least `min_parts`
// components at the default Θ, sorted by name.
std::vector<std::string> FlightgearModels(size_t min_parts) {
  std::vector<std::string> out;
  fs::path dir = fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data" / "meshes" / "flightgear";
  if (!fs::exists(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".obj") continue;
    extract::Model m;
    if (!Load(entry.path().string(), m)) continue;
    if (extract::Segment(m, extract::Params()).components.size() >= min_parts) out.push_back(entry.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// noise [--rho R] [--evaluations N] [--seeds S] [--flightgear] [MODEL...]
int Noise(std::vector<std::string> args, const fs::path& tmp) {
  std::vector<double> rhos = {0.001, 0.01};
  std::vector<int> budgets = {400, 1000};
  uint64_t seeds = 3;
  std::vector<std::string> models;
  bool flightgear = false;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--rho" && i + 1 < args.size()) {
      rhos = {std::atof(args[++i].c_str())};
    } else if (args[i] == "--evaluations" && i + 1 < args.size()) {
      budgets = {std::atoi(args[++i].c_str())};
    } else if (args[i] == "--seeds" && i + 1 < args.size()) {
      seeds = std::strtoull(args[++i].c_str(), nullptr, 10);
    } else if (args[i] == "--flightgear") {
      flightgear = true;
    } else {
      models.push_back(args[i]);
    }
  }
  if (flightgear) {
    std::vector<std::string> fg = FlightgearModels(20);
    if (fg.empty()) fmt::print("(../shared/data not found: no flightgear models)\n");
    models.insert(models.end(), fg.begin(), fg.end());
  }
  if (models.empty()) {
    DiagnosticEngine diags;
    Compilation c = CompileFile(std::string(SG_SOURCE_DIR) + "/examples/office_tower.sg", diags);
    StartShape lot;
    lot.footprint = {{0, 0, 0}, {30, 0, 0}, {30, 0, 20}, {0, 0, 20}};
    DeriveResult r = Derive(*c.program, {lot}, {});
    std::string path = (tmp / "office_tower.glb").string(), error;
    if (!WriteMesh(r.mesh, path, MeshFormat::Glb, error)) {
      fmt::print(stderr, "{}\n", error);
      return 1;
    }
    models.push_back(path);
    fs::path house = fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data" / "meshes" / "easy3d_house.obj";
    if (fs::exists(house)) {
      models.push_back(house.string());
    } else {
      fmt::print("(../shared/data not found: easy3d_house.obj is skipped)\n");
    }
  }
  fmt::print("Robustness to noise: Γ* = Γ of the clean model's default extraction, with its pattern count; within ε means "
             "Φ <= {:g}; 'kept' means repetitions and patterns within 10 % of the clean model's\n",
             kEpsilon);
  fmt::print("Γ is written alphabet/nonterminals/repetitions/components/patterns.\n");
  fmt::print("{:<26} {:>5} {:>4}  {:<24} {:<24} {:>7}", "model", "rho%", "seed", "Γ* (clean)", "unguided Γ", "Φ");
  for (int b : budgets) fmt::print("  {:<24} {:>7} {:>5} {:>6}", fmt::format("guided Γ' ({})", b), "Φ", "kept", "s");
  fmt::print("\n");
  int all_runs = 0;
  std::vector<int> all_kept(budgets.size(), 0);
  for (const std::string& path : models) {
    extract::Model clean;
    if (!Load(path, clean)) return 1;
    extract::Params defaults;
    extract::Segmentation s = extract::Segment(clean, defaults);
    extract::GrammarValues star = extract::Approximate(clean, extract::Discover(clean, s, defaults), defaults);
    extract::Target target = TargetOf(star);
    int runs = 0, unguided_within = 0;
    std::vector<int> within(budgets.size(), 0), kept(budgets.size(), 0);
    for (double rho : rhos) {
      for (uint64_t seed = 1; seed <= seeds; ++seed) {
        extract::Model noisy = clean;
        extract::DisplaceVertices(noisy, rho, seed);
        extract::Segmentation ns = extract::Segment(noisy, defaults);
        extract::GrammarValues plain = extract::Approximate(noisy, extract::Discover(noisy, ns, defaults), defaults);
        double plain_phi = extract::Phi(plain, target);
        ++runs;
        unguided_within += plain_phi <= kEpsilon;
        fmt::print("{:<26} {:>5.1f} {:>4}  {:<24} {:<24} {:>7.4f}", fs::path(path).filename().string(), 100 * rho, seed,
                   Short(star), Short(plain), plain_phi);
        for (size_t b = 0; b < budgets.size(); ++b) {
          extract::GuideOptions o;
          o.max_evaluations = budgets[b];
          extract::GuideResult g = extract::Guide(noisy, target, defaults, o);
          within[b] += g.phi <= kEpsilon;
          bool keeps = KeepsPatterns(g.reached, star);
          kept[b] += keeps;
          fmt::print("  {:<24} {:>7.4f} {:>5} {:>6.1f}", Short(g.reached), g.phi, keeps ? "yes" : "no", g.seconds);
        }
        fmt::print("\n");
        std::fflush(stdout);
      }
    }
    fmt::print("{:<26} within ε: unguided {}/{}", fs::path(path).filename().string(), unguided_within, runs);
    for (size_t b = 0; b < budgets.size(); ++b) {
      fmt::print(", guided {}/{} ({} evaluations; patterns kept {}/{})", within[b], runs, budgets[b], kept[b], runs);
      all_kept[b] += kept[b];
    }
    fmt::print("\n");
    all_runs += runs;
  }
  for (size_t b = 0; b < budgets.size(); ++b) {
    fmt::print("all models, {} evaluations: repetitions and patterns kept within 10 % in {}/{} runs\n", budgets[b],
               all_kept[b], all_runs);
  }
  return 0;
}

int Sweep(const std::string& path, const std::string& csv_path) {
  extract::Model m;
  if (!Load(path, m)) return 1;
  // The reachable range of each value, from f at 64 points of Θ's box.
  std::vector<extract::GrammarSample> samples = extract::SampleGrammars(m, extract::Params(), 64);
  std::ofstream csv(csv_path);
  csv << "value,target,reached,phi,evaluations,seconds\n";
  fmt::print("Sweep on {}: each target alone, Γ' reached\n", fs::path(path).filename().string());
  fmt::print("{:<12} {:>10} {:>10} {:>8} {:>6} {:>7}\n", "value", "target", "reached", "phi", "evals", "s");
  const char* names[] = {"alphabet", "components"};
  for (int which = 0; which < 2; ++which) {
    double lo = 1e300, hi = 0;
    for (const extract::GrammarSample& s : samples) {
      double v = which == 0 ? s.values.alphabet : s.values.components;
      lo = std::min(lo, std::max(v, 1.0));
      hi = std::max(hi, v);
    }
    // From a third of the smallest value sampled to twice the largest, so
    // the plot also shows where the model stops giving what is asked.
    lo = std::max(1.0, lo / 3);
    hi *= 2;
    const int steps = 10;
    for (int k = 0; k < steps; ++k) {
      double want = std::round(lo * std::pow(hi / lo, k / double(steps - 1)));
      extract::Target t;
      t.value[which == 0 ? 0 : 3] = want;
      extract::GuideResult g = extract::Guide(m, t, extract::Params(), {});
      double got = which == 0 ? g.reached.alphabet : g.reached.components;
      fmt::print("{:<12} {:>10g} {:>10g} {:>8.4f} {:>6} {:>7.2f}\n", names[which], want, got, g.phi, g.evaluations,
                 g.seconds);
      csv << fmt::format("{},{},{},{},{},{}\n", names[which], want, got, g.phi, g.evaluations, g.seconds);
      std::fflush(stdout);
    }
  }
  return csv.good() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string what = argc > 1 ? argv[1] : "";
  fs::path tmp = fs::temp_directory_path() / fmt::format("guide_experiments_{}", ::getpid());
  fs::create_directories(tmp);
  int rc = 2;
  if (what == "figure7") {
    rc = Figure7();
  } else if (what == "noise") {
    rc = Noise(std::vector<std::string>(argv + 2, argv + argc), tmp);
  } else if (what == "displace" && argc == 6) {
    // The noisy model itself, as OBJ, to look at or to extract with the CLI.
    extract::Model m;
    if (!Load(argv[2], m)) return 1;
    extract::DisplaceVertices(m, std::atof(argv[3]), std::strtoull(argv[4], nullptr, 10));
    IndexedMesh out;
    out.positions = m.positions;
    out.part_names = m.part_names;
    for (size_t t = 0; t < m.triangles.size(); ++t) {
      out.face_first.push_back(static_cast<uint32_t>(out.face_indices.size()));
      out.face_indices.insert(out.face_indices.end(), m.triangles[t].begin(), m.triangles[t].end());
      out.face_part.push_back(m.triangle_part[t]);
    }
    std::ofstream(argv[5]) << ObjText(out);
    rc = 0;
  } else if (what == "sweep" && argc == 4) {
    rc = Sweep(argv[2], argv[3]);
  } else {
    fmt::print(stderr,
               "usage: guide_experiments figure7 | noise [--rho R] [--evaluations N] [--seeds S] [--flightgear] [MODEL...] | sweep MODEL OUT.csv | displace MODEL RHO SEED "
               "OUT.obj\n");
  }
  fs::remove_all(tmp);
  return rc;
}

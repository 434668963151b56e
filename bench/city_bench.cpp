// City-scale proceduralization (the issue "Colour and texture ... cities"):
// for each CityJSON subset of ../shared/data/cities, the library extraction's
// compression (polygons and bytes), the per-building fidelity of the library
// derived again (Hausdorff against each building's diagonal), and its time;
// then each library built on the other city's footprints, tiled to at least
// 1,000 lots, timed per 1,000 lots, with how far any building strays outside
// its lot. Times are medians of --runs runs, measured in this run.
//
//   build/bench/city_bench [--runs 3]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "compiler/check/check.h"
#include "extractor/city.h"
#include "runtime/export/export.h"

namespace fs = std::filesystem;
using namespace sg;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// The footprints of a library's city, copied side by side until there are at
// least `want` lots: a district of that many buildings.
bool TiledFootprints(const fs::path& footprints, size_t want, const fs::path& out, size_t& lots, std::string& error) {
  std::string text;
  if (!ReadFile(footprints.string(), text, error, 1ull << 30)) return false;
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.contains("features")) {
    error = "not a GeoJSON FeatureCollection";
    return false;
  }
  const nlohmann::json features = doc["features"];
  if (features.empty()) {
    error = "no footprints";
    return false;
  }
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& f : features) {
    for (const auto& c : f["geometry"]["coordinates"][0]) {
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], c[k].get<double>());
        hi[k] = std::max(hi[k], c[k].get<double>());
      }
    }
  }
  double step = std::max(hi[0] - lo[0], hi[1] - lo[1]) + 50;
  size_t copies = (want + features.size() - 1) / features.size();
  size_t side = static_cast<size_t>(std::ceil(std::sqrt(static_cast<double>(copies))));
  nlohmann::json all = nlohmann::json::array();
  for (size_t k = 0; k < copies; ++k) {
    double dx = step * static_cast<double>(k % side), dy = step * static_cast<double>(k / side);
    for (nlohmann::json f : features) {
      for (auto& c : f["geometry"]["coordinates"][0]) {
        c[0] = c[0].get<double>() + dx;
        c[1] = c[1].get<double>() + dy;
      }
      all.push_back(f);
    }
  }
  doc["features"] = all;
  lots = all.size();
  return WriteFileAtomic(out.string(), doc.dump(), error);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0) runs = std::max(1, std::atoi(argv[i + 1]));
  }
  fs::path data = fs::path(SG_SOURCE_DIR) / ".." / "shared" / "data" / "cities";
  fs::path work = fs::temp_directory_path() / "splitgram_city_bench";
  fs::remove_all(work);
  const std::vector<std::string> cities = {"rotterdam_subset.city.json", "zurich_subset_lod2.city.json"};
  fmt::print("City libraries ({} runs each; times are medians)\n\n", runs);
  fmt::print("| city | buildings | parts | lots | assets | polygons in -> out | polygon reduction | bytes in -> out | "
             "byte reduction | buildings within 1 % | worst Hausdorff | median Hausdorff | extract s |\n");
  fmt::print("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& c : cities) {
    std::vector<double> seconds;
    extract::CityExtraction e;
    for (int r = 0; r < runs; ++r) {
      fs::path out = work / fs::path(c).stem();
      fs::remove_all(out);
      fs::create_directories(out);
      std::string error;
      e = extract::CityExtraction();
      auto t0 = std::chrono::steady_clock::now();
      if (!extract::ExtractCity((data / c).string(), out.string(), {}, e, error)) {
        fmt::print(stderr, "city_bench: {}\n", error);
        return 1;
      }
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const extract::CityReport& r = e.report;
    fmt::print("| {} | {} | {} | {} | {} | {} -> {} | {:.1f} % | {} -> {} | {:.1f} % | {} of {} | {:.3f} % | {:.3f} % | {:.2f} |\n",
               c, r.buildings, r.parts, r.lots, r.asset_parts, r.input_polygons, r.output_polygons,
               100 * r.polygon_reduction(), r.input_bytes + r.texture_bytes, r.grammar_bytes + r.lots_bytes + r.asset_bytes,
               100 * r.byte_reduction(), r.buildings_within, r.buildings, 100 * r.worst_hausdorff_ratio,
               100 * r.median_hausdorff_ratio, Median(seconds));
  }
  fmt::print("\nNew districts: each library on the other city's footprints, tiled to at least 1,000 lots\n\n");
  fmt::print("| library | footprints of | lots | triangles | derive s | s per 1,000 lots | worst outside its lot (m) |\n");
  fmt::print("|---|---|---|---|---|---|---|\n");
  for (size_t i = 0; i < cities.size(); ++i) {
    const std::string& lib = cities[i];
    const std::string& other = cities[1 - i];
    fs::path tiled = work / (fs::path(other).stem().string() + "_tiled.geojson");
    size_t lots = 0;
    std::string error;
    if (!TiledFootprints(work / fs::path(other).stem() / "footprints.geojson", 1000, tiled, lots, error)) {
      fmt::print(stderr, "city_bench: {}\n", error);
      return 1;
    }
    std::vector<double> seconds;
    extract::CityDerivation d;
    for (int r = 0; r < std::max(runs, 5); ++r) {
      d = extract::CityDerivation();
      if (!extract::DeriveCity((work / fs::path(lib).stem() / "city.sg").string(), tiled.string(), 0, d, error)) {
        fmt::print(stderr, "city_bench: {}\n", error);
        return 1;
      }
      seconds.push_back(d.seconds);
    }
    double outside = 0;
    for (double o : d.outside) outside = std::max(outside, o);
    fmt::print("| {} | {} | {} | {} | {:.3f} | {:.3f} | {:.4f} |\n", lib, other, d.lots, d.triangles, Median(seconds),
               1000 * Median(seconds) / static_cast<double>(d.lots), outside);
  }
  fmt::print("\nTargets (the issue): polygon reduction >= 90 %; every building within 1 % (Hausdorff); a subset in under "
             "60 s on 2 cores; every building within its lot.\n");
  return 0;
}

// Point clouds (issue #18): segmentation against a ground truth, completion
// on synthetic scans with a known truth, and speed on a million points.
// Figures are medians over --runs; nothing here is asserted (ctest's gates
// are in tests/realdata/points_realdata_test.cpp).
//
//   cloud_bench [--runs N] [--million] [--scans N]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "driver/roundtrip.h"
#include "extractor/extract.h"
#include "extractor/points/cloud_eval.h"
#include "extractor/points/cloud_segment.h"
#include "extractor/points/complete.h"

namespace fs = std::filesystem;
namespace pts = sg::extract::points;

namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

std::string Shared() { return fs::path(SG_SOURCE_DIR).parent_path() / "shared" / "data"; }

bool MeshOf(const std::string& path, sg::Mesh& mesh) {
  std::string error;
  if (path.size() > 3 && path.substr(path.size() - 3) == ".sg") {
    sg::extract::GrammarValues g;
    sg::DeriveResult r;
    if (!sg::extract::EvaluateFile(path, g, error, &r)) return fmt::print(stderr, "{}\n", error), false;
    mesh = std::move(r.mesh);
    return true;
  }
  if (!sg::MeshFromFile(path, sg::DeriveLimits{}, mesh, error)) return fmt::print(stderr, "{}\n", error), false;
  return true;
}

void Segmentation(int runs) {
  std::string path = Shared() + "/pointclouds/cgal_building.ply";
  sg::points::PointCloud cloud;
  std::string error;
  if (!sg::points::ReadPointCloud(path, cloud, error)) {
    fmt::print("segmentation: skipped: {}\n", error);
    return;
  }
  std::vector<int> truth;
  for (double v : cloud.Find("segment_index")->values) truth.push_back(int(v));
  for (auto method : {pts::CloudParams::Method::Ransac, pts::CloudParams::Method::Grow}) {
    std::vector<double> secs, ari, iou;
    size_t comps = 0;
    for (int r = 0; r < runs; ++r) {
      pts::CloudParams p;
      p.method = method;
      p.seed = uint64_t(r + 1);
      double t = Now();
      pts::CloudSegmentation seg = pts::SegmentCloud(cloud, p, nullptr);
      secs.push_back(Now() - t);
      pts::SegmentationScore s = pts::ScoreSegmentation(seg.of_point, truth);
      ari.push_back(s.ari);
      iou.push_back(s.mean_iou);
      comps = seg.components.size();
    }
    fmt::print("segmentation  cgal_building.ply ({} points, 19 true segments), {}: ARI {:.3f} (min {:.3f}, max {:.3f}), "
               "mean best IoU {:.3f}, {} components, {:.2f} s (median of {})\n",
               cloud.size(), method == pts::CloudParams::Method::Ransac ? "RANSAC loop" : "region growing", Median(ari),
               *std::min_element(ari.begin(), ari.end()), *std::max_element(ari.begin(), ari.end()), Median(iou), comps,
               Median(secs), runs);
  }
}

void Completion(int scans) {
  const std::vector<std::string> scenes = {std::string(SG_SOURCE_DIR) + "/examples/house_gable.sg",
                                           std::string(SG_SOURCE_DIR) + "/examples/office_tower.sg",
                                           Shared() + "/meshes/flightgear/Cinema90x54.obj"};
  fmt::print("\ncompletion    scene | noise (share of diagonal) | removed | recall before -> after | precision all, added "
             "| added points | seconds\n");
  for (const std::string& scene : scenes) {
    sg::Mesh truth;
    if (!MeshOf(scene, truth)) continue;
    for (double noise : {0.001, 0.005}) {
      std::vector<double> rb, ra, pa, pd, add, secs, removed;
      for (int k = 0; k < scans; ++k) {
        pts::ScanOptions so;
        so.noise = noise;
        so.seed = uint64_t(11 + k);
        pts::SyntheticScan scan = pts::MakeScan(truth, so);
        removed.push_back(100.0 * double(scan.removed.size()) / double(so.points));
        double t = Now();
        pts::IcpCache cache;
        pts::CloudParams params;
        pts::CloudSegmentation seg = pts::SegmentCloud(scan.scan, params, &cache);
        pts::Completion c = pts::Complete(scan.scan, seg, {}, &cache);
        secs.push_back(Now() - t);
        pts::CompletionScore s = pts::ScoreCompletion(truth, scan, c.cloud, scan.scan.size());
        rb.push_back(s.recall_before);
        ra.push_back(s.recall);
        pa.push_back(s.precision);
        pd.push_back(s.precision_added);
        add.push_back(s.added_percent);
      }
      fmt::print("completion    {} | {:.1f} % | {:.0f} % | {:.1f} % -> {:.1f} % | {:.1f} %, {:.1f} % | +{:.1f} % | {:.2f}\n",
                 fs::path(scene).filename().string(), noise * 100, Median(removed), 100 * Median(rb), 100 * Median(ra),
                 100 * Median(pa), 100 * Median(pd), Median(add), Median(secs));
    }
  }
}

void Million() {
  sg::Mesh truth;
  if (!MeshOf(std::string(SG_SOURCE_DIR) + "/examples/office_tower.sg", truth)) return;
  pts::ScanOptions so;
  so.points = 1'000'000;
  so.hole_share = 0;
  so.noise = 0.001;
  pts::SyntheticScan scan = pts::MakeScan(truth, so);
  pts::IcpCache cache;
  pts::CloudParams params;
  double t = Now();
  pts::CloudSegmentation seg = pts::SegmentCloud(scan.scan, params, &cache);
  double first = Now() - t;
  // The guided search labels again for every θ_geo it tries: the cache answers the pairs it has seen.
  params.geo *= 1.5;
  double t2 = Now();
  pts::LabelComponents(scan.scan, seg, params, &cache);
  double again = Now() - t2;
  fmt::print("\nspeed         {} points (office_tower.sg sampled, noise 0.1 %): segmented and labelled in {:.2f} s "
             "(normals {:.2f}, planes {:.2f}, clusters {:.2f}, labels {:.2f}); {} components, {} labels\n",
             scan.scan.size(), first, seg.seconds_normals, seg.seconds_planes, seg.seconds_clusters,
             seg.seconds_labels, seg.components.size(), seg.labels);
  fmt::print("icp cache     labelling again with θ_geo x 1.5: {:.3f} s; {} lookups, {} hits ({:.0f} %)\n", again,
             cache.lookups(), cache.hits(), cache.lookups() ? 100.0 * double(cache.hits()) / double(cache.lookups()) : 0);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3, scans = 3;
  bool million = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--scans") && i + 1 < argc) scans = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--million")) million = true;
  }
  Segmentation(runs);
  Completion(scans);
  if (million) Million();
  return 0;
}

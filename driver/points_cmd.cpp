#include "driver/points_cmd.h"

#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "driver/roundtrip.h"
#include "extractor/points/cloud_eval.h"
#include "runtime/points/point_cloud.h"

namespace sg {
namespace {

namespace pts = extract::points;
constexpr int kOk = 0, kUsage = 2;

void AddParams(CLI::App* c, PointsArgs& a) {
  c->add_option("scan", a.scan, "Point cloud: PLY (ASCII or binary), PCD, XYZ or PTS")->required();
  c->add_option("-o,--output", a.out, "Write the cloud with `segment` and `label` per point (binary PLY)");
  c->add_option("--num", a.params.num, "θ_num: plane-fitting rounds, the most planar segments expected")->capture_default_str();
  c->add_option("--den", a.params.den, "θ_den: a component's fewest points, as a share of the scan")->capture_default_str();
  c->add_option("--geo", a.params.geo, "θ_geo: mean ICP correspondence distance, over the spacing, within one label")
      ->capture_default_str();
  c->add_option("--dir", a.params.dir, "θ_dir: degrees a point's normal may turn from its plane's")->capture_default_str();
  c->add_option("--distance", a.params.distance, "A plane's inliers lie within this many spacings of it")->capture_default_str();
  c->add_option("--cluster", a.params.cluster, "Euclidean clustering's tolerance, in spacings")->capture_default_str();
  const std::map<std::string, pts::CloudParams::Method> methods = {{"ransac", pts::CloudParams::Method::Ransac},
                                                                   {"grow", pts::CloudParams::Method::Grow}};
  c->add_option("--method", a.params.method, "Planes by region growing (grow) or the RANSAC loop (ransac)")
      ->transform(CLI::CheckedTransformer(methods))
      ->default_str("ransac");
  c->add_flag("--json", a.json, "Print JSON");
}

nlohmann::json SegmentationJson(const pts::CloudSegmentation& s, size_t points) {
  size_t planar = 0;
  for (const auto& c : s.components) planar += c.planar ? 1 : 0;
  return {{"points", points},
          {"spacing", s.spacing},
          {"noise", s.noise},
          {"normals_estimated", s.normals_estimated},
          {"components", s.components.size()},
          {"planar", planar},
          {"labels", s.labels},
          {"outliers", s.outliers},
          {"icp_pairs", s.icp_pairs},
          {"icp_hits", s.icp_hits},
          {"seconds", {{"normals", s.seconds_normals}, {"planes", s.seconds_planes}, {"clusters", s.seconds_clusters},
                       {"labels", s.seconds_labels}}}};
}

std::string SegmentationText(const pts::CloudSegmentation& s, size_t points) {
  size_t planar = 0;
  for (const auto& c : s.components) planar += c.planar ? 1 : 0;
  return fmt::format(
      "points       {}\nspacing      {:.4g}   noise {:.3g}{}\ncomponents   {} ({} planar), {} labels, {} outliers\n"
      "icp          {} pairs, {} from the cache\nseconds      normals {:.2f}, planes {:.2f}, clusters {:.2f}, labels {:.2f}\n",
      points, s.spacing, s.noise, s.normals_estimated ? "   (normals estimated)" : "", s.components.size(), planar,
      s.labels, s.outliers, s.icp_pairs, s.icp_hits, s.seconds_normals, s.seconds_planes, s.seconds_clusters,
      s.seconds_labels);
}

int RunSegment(const PointsArgs& a, std::ostream& out, std::ostream& err) {
  points::PointCloud cloud;
  std::string error;
  if (!points::ReadPointCloud(a.scan, cloud, error)) {
    err << "splitgram segment: error: " << error << "\n";
    return kUsage;
  }
  const points::PointCloud::Attribute* truth = nullptr;
  if (!a.truth.empty() && !(truth = cloud.Find(a.truth))) {
    err << fmt::format("splitgram segment: error: {} has no per-point attribute `{}`\n", a.scan, a.truth);
    return kUsage;
  }
  for (const auto& w : cloud.warnings) err << "splitgram segment: warning: " << w << "\n";
  pts::IcpCache cache;
  pts::CloudSegmentation seg = pts::SegmentCloud(cloud, a.params, &cache);
  nlohmann::json j = SegmentationJson(seg, cloud.size());
  std::string text = SegmentationText(seg, cloud.size());
  if (truth) {
    std::vector<int> t(truth->values.size());
    for (size_t i = 0; i < t.size(); ++i) t[i] = int(truth->values[i]);
    pts::SegmentationScore sc = pts::ScoreSegmentation(seg.of_point, t);
    j["truth"] = {{"attribute", a.truth},         {"ari", sc.ari},
                  {"ari_with_unassigned", sc.ari_with_unassigned}, {"mean_iou", sc.mean_iou},
                  {"best_iou", sc.best_iou},      {"truth_segments", sc.truth_segments},
                  {"scored_points", sc.scored_points}};
    text += fmt::format("truth        `{}`: ARI {:.4f} over {} assigned points ({:.4f} with the unassigned as a class), "
                        "mean best IoU {:.3f} over {} segments\n",
                        a.truth, sc.ari, sc.scored_points, sc.ari_with_unassigned, sc.mean_iou, sc.truth_segments);
  }
  if (!a.out.empty()) {
    points::PointCloud o = cloud;
    o.normal = seg.normals;
    // Each Add may move the attributes: fill one before adding the next.
    auto& sa = o.Add("segment");
    for (size_t i = 0; i < o.size(); ++i) sa.values[i] = seg.of_point[i];
    auto& la = o.Add("label");
    for (size_t i = 0; i < o.size(); ++i) {
      int c = seg.of_point[i];
      la.values[i] = c >= 0 ? seg.components[size_t(c)].label : -1;
    }
    if (!points::WritePointCloud(a.out, o, error)) {
      err << "splitgram segment: error: " << error << "\n";
      return kUsage;
    }
  }
  out << (a.json ? j.dump() + "\n" : text);
  return kOk;
}

int RunComplete(const PointsArgs& a, std::ostream& out, std::ostream& err) {
  if (a.out.empty()) {
    err << "splitgram complete: error: give the completed cloud's file with -o OUT.ply\n";
    return kUsage;
  }
  points::PointCloud cloud;
  std::string error;
  if (!points::ReadPointCloud(a.scan, cloud, error)) {
    err << "splitgram complete: error: " << error << "\n";
    return kUsage;
  }
  for (const auto& w : cloud.warnings) err << "splitgram complete: warning: " << w << "\n";
  pts::IcpCache cache;
  pts::CloudSegmentation seg = pts::SegmentCloud(cloud, a.params, &cache);
  pts::CompletionOptions co = a.completion;
  co.consensus = !a.no_consensus;
  co.holes = !a.no_holes;
  co.hull = !a.no_hull;
  pts::Completion c = pts::Complete(cloud, seg, co, &cache);
  if (!points::WritePointCloud(a.out, c.cloud, error)) {
    err << "splitgram complete: error: " << error << "\n";
    return kUsage;
  }
  double added = double(c.consensus_points + c.hole_points);
  if (a.json) {
    nlohmann::json j = SegmentationJson(seg, cloud.size());
    j["completion"] = {{"input_points", c.input_points},   {"consensus_points", c.consensus_points},
                       {"hole_points", c.hole_points},     {"added_percent", 100 * added / double(c.input_points)},
                       {"consensus_labels", c.consensus_labels}, {"holes_filled", c.holes_filled},
                       {"seconds", c.seconds},             {"icp_cache_hit_rate", cache.lookups() ? double(cache.hits()) / double(cache.lookups()) : 0}};
    out << j.dump() << "\n";
  } else {
    out << SegmentationText(seg, cloud.size())
        << fmt::format("completed    {} points: +{} from consensus models ({} labels), +{} closing {} holes in planes "
                       "(+{:.1f} %)\nicp cache    {} lookups, {} hits\nwrote        {}\n",
                       c.cloud.size(), c.consensus_points, c.consensus_labels, c.hole_points, c.holes_filled,
                       100 * added / double(c.input_points), cache.lookups(), cache.hits(), a.out);
  }
  return kOk;
}

int RunSample(const PointsArgs& a, std::ostream& out, std::ostream& err) {
  if (a.out.empty()) {
    err << "splitgram sample: error: give the scan's file with -o OUT.ply\n";
    return kUsage;
  }
  if (!(a.holes >= 0 && a.holes < 1) || !(a.noise >= 0 && a.noise < 1) || !(a.hole_radius > 0 && a.hole_radius < 1) ||
      a.points == 0 || a.points > 50'000'000) {
    err << "splitgram sample: error: --holes and --noise are shares from 0 to 1, --hole-radius above 0, --points from 1 to "
           "50000000\n";
    return kUsage;
  }
  Mesh mesh;
  std::string error;
  if (!LoadComparable(a.model, DeriveLimits{}, mesh, error)) {
    err << fmt::format("splitgram sample: error: cannot read `{}`: {}\n", a.model, error);
    return kUsage;
  }
  pts::ScanOptions so;
  so.points = a.points;
  so.hole_share = a.holes;
  so.hole_radius = a.hole_radius;
  so.noise = a.noise;
  so.seed = a.seed;
  pts::SyntheticScan scan = pts::MakeScan(mesh, so);
  if (scan.scan.size() == 0) {
    err << fmt::format("splitgram sample: error: `{}` has no surface to sample\n", a.model);
    return kUsage;
  }
  if (!points::WritePointCloud(a.out, scan.scan, error)) {
    err << "splitgram sample: error: " << error << "\n";
    return kUsage;
  }
  out << fmt::format("wrote {}: {} points ({} removed in {} holes, noise σ = {:.3g} % of the {:.4g} diagonal), in the "
                     "mesh's frame (y up for a grammar)\n",
                     a.out, scan.scan.size(), scan.removed.size(), scan.holes, 100 * a.noise, scan.diagonal);
  return kOk;
}

}  // namespace

void PointsCommands::Add(CLI::App& app) {
  sample = app.add_subcommand("sample", "Sample a grammar's or mesh's surface as a scan, with holes and noise if asked");
  sample->add_option("model", args.model, "Grammar (.sg, derived first) or mesh file")->required();
  sample->add_option("-o,--output", args.out, "The scan (binary PLY)")->required();
  sample->add_option("--points", args.points, "Points drawn from the surface, area-weighted")->capture_default_str();
  sample->add_option("--holes", args.holes, "Share of the points removed in holes")->capture_default_str();
  sample->add_option("--hole-radius", args.hole_radius, "Each hole a ball of this share of the diagonal")
      ->capture_default_str();
  sample->add_option("--noise", args.noise, "σ of Gaussian noise, as a share of the diagonal")->capture_default_str();
  sample->add_option("--seed", args.seed, "Random seed")->capture_default_str();
  segment = app.add_subcommand("segment", "Segment and label a point cloud: planes (RANSAC) and clusters, labels by ICP");
  AddParams(segment, args);
  segment->add_option("--truth", args.truth, "Score against this per-point attribute of ground-truth segments (ARI, IoU)");
  complete = app.add_subcommand(
      "complete", "Complete a scan: consensus models of each label placed on its members, holes in planes closed");
  AddParams(complete, args);
  complete->add_flag("--no-consensus", args.no_consensus, "Add no points from consensus models");
  complete->add_flag("--no-holes", args.no_holes, "Close no holes in planes");
  complete->add_flag("--no-hull", args.no_hull,
                     "A hole touching a plane's edge stays open (by default the convex hull of the plane's points bounds it)");
  complete->add_option("--max-hole-share", args.completion.max_hole_share,
                       "Largest hole closed, as a share of its plane's area")
      ->capture_default_str();
}

int PointsCommands::Run(std::ostream& out, std::ostream& err) {
  if (segment->parsed()) return RunSegment(args, out, err);
  if (sample->parsed()) return RunSample(args, out, err);
  return RunComplete(args, out, err);
}

}  // namespace sg

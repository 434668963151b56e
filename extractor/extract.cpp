#include "extractor/extract.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <regex>
#include <set>

#include <fmt/format.h>

#include "compiler/check/check.h"
#include "extractor/verify.h"
#include "runtime/compare/compare.h"
#include "runtime/export/export.h"

namespace sg::extract {

namespace fs = std::filesystem;

namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The label of every component after subtree similarity (-1 for none).
std::vector<int> ComponentLabels(const Extraction& e) {
  std::vector<int> out(e.segmentation.components.size(), -1);
  for (const Node& n : e.discovery.nodes) {
    if (n.component >= 0) out[static_cast<size_t>(n.component)] = n.label;
  }
  return out;
}

}  // namespace

std::string GrammarStem(const std::string& model_path) {
  std::string stem = fs::path(model_path).stem().string();
  for (char& ch : stem) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
  }
  return stem;
}

namespace {

// Sets the parameters an extracted grammar records (`@Extracted` on its
// start rule); false with a reason when it does not compile or records none.
bool ParamsFromGrammar(const std::string& path, Params& out, std::string& error) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(path, diags);
  if (c.program == nullptr || diags.has_errors()) {
    error = fmt::format("`{}` does not compile", path);
    return false;
  }
  if (c.program->extracted_params.empty()) {
    error = fmt::format("`{}` records no parameters (no `@Extracted` on its start rule)", path);
    return false;
  }
  for (const auto& [name, value] : c.program->extracted_params) {
    if (!out.Set(fmt::format("{}={}", name, value), error)) {
      error = fmt::format("`{}`: {}", path, error);
      return false;
    }
  }
  return true;
}

}  // namespace

bool StartParams(const std::string& from, const std::vector<std::string>& params, Params& out, std::string& error) {
  out = Params();
  if (!from.empty() && !ParamsFromGrammar(from, out, error)) {
    error = "--from " + error;
    return false;
  }
  // --param wins over what a --from grammar recorded.
  for (const std::string& p : params) {
    if (!out.Set(p, error)) {
      error = "--param " + error;
      return false;
    }
  }
  return true;
}

bool EvaluateFile(const std::string& path, GrammarValues& out, std::string& error, DeriveResult* derived) {
  DiagnosticEngine diags;
  Compilation c = CompileFile(path, diags);
  if (c.program == nullptr || diags.has_errors()) {
    for (const Diagnostic& d : diags.diagnostics()) {
      if (d.severity == Severity::Error) {
        error = RenderText(d, c.sources, false);
        break;
      }
    }
    if (error.empty()) error = fmt::format("`{}` does not compile", path);
    return false;
  }
  StartShape start = RecordedStart(*c.program);
  DeriveOptions opts;
  DeriveResult r = Derive(*c.program, {start}, opts);
  if (!r.ok()) {
    for (const Diagnostic& d : r.diagnostics) {
      if (d.severity == Severity::Error) {
        error = RenderText(d, c.sources, false);
        break;
      }
    }
    return false;
  }
  out = Evaluate(*c.program, r);
  if (derived) *derived = std::move(r);
  return true;
}

bool Extract(const std::string& model_path, const std::string& out_dir, const ExtractOptions& options,
             Extraction& e, std::string& error) {
  auto t0 = std::chrono::steady_clock::now();
  Model model;
  if (!LoadModel(model_path, options.load, model, error)) {
    error = fmt::format("cannot read `{}`: {}", model_path, error);
    return false;
  }
  return ExtractModel(std::move(model), Since(t0), out_dir, options, e, error);
}

bool ExtractModel(Model model, double read_seconds, const std::string& out_dir, const ExtractOptions& options,
                  Extraction& e, std::string& error) {
  e.model = std::move(model);
  const Model& m = e.model;
  e.stages.push_back({"read", read_seconds,
                      fmt::format("{} triangles ({} degenerate and {} duplicate dropped), {} parts, {}-up, diagonal {:.4g}",
                                  m.triangles.size(), m.dropped_degenerate, m.dropped_duplicate, m.part_names.size(),
                                  m.up == UpAxis::Z ? "z" : "y", m.diagonal)});
  auto t0 = std::chrono::steady_clock::now();
  e.segmentation = Segment(m, options.params);
  e.stages.push_back({"segment", Since(t0),
                      fmt::format("{} connected parts ({} grown into regions), {} components, {} labels ({} members "
                                  "turned and {} labelled apart so that each is derived as it is; noise floor {:.3g})",
                                  e.segmentation.connected_parts, e.segmentation.grown_parts,
                                  e.segmentation.components.size(), e.segmentation.labels, e.segmentation.refitted,
                                  e.segmentation.relabelled, e.segmentation.noise)});
  t0 = std::chrono::steady_clock::now();
  e.discovery = Discover(m, e.segmentation, options.params);
  size_t patterns = 0, singles = 0, depth = 0;
  std::vector<int> reach = ReachableLabels(e.discovery);
  for (int l : reach) {
    patterns += e.discovery.rules[static_cast<size_t>(l)].patterns.size();
    singles += e.discovery.rules[static_cast<size_t>(l)].singles.size();
  }
  for (const Node& n : e.discovery.nodes) {
    size_t dd = 0;
    for (int p = n.parent; p >= 0; p = e.discovery.nodes[static_cast<size_t>(p)].parent) ++dd;
    depth = std::max(depth, dd);
  }
  e.label_deviation = LabelDeviations(m, e.segmentation, e.discovery);
  size_t worst = 0;
  for (size_t l = 0; l < e.label_deviation.size(); ++l) {
    if (e.label_deviation[l] > e.label_deviation[worst]) worst = l;
  }
  std::string deviation =
      e.label_deviation.empty()
          ? std::string()
          : fmt::format("; the farthest copy lies {:.3g} ({:.4f}% of the diagonal) from its part, in {}",
                        e.label_deviation[worst], 100 * e.label_deviation[worst] / std::max(m.diagonal, 1e-300),
                        e.discovery.rules[worst].name);
  e.stages.push_back({"discover", Since(t0),
                      fmt::format("instance tree of {} nodes, depth {}; {} labels after subtree similarity ({} nodes "
                                  "relabelled, {} children not every instance has alike moved to the root); {} rules, {} "
                                  "patterns, {} single placements{}",
                                  e.discovery.nodes.size(), depth, e.discovery.rules.size() - 1,
                                  e.discovery.relabelled, e.discovery.lifted, reach.size(), patterns, singles, deviation)});
  t0 = std::chrono::steady_clock::now();
  std::string stem = options.stem.empty() ? GrammarStem(m.path) : options.stem;
  e.emitted = Emit(m, e.segmentation, e.discovery, options.params, stem);
  if (!WriteGrammar(e.emitted, out_dir, stem, error)) return false;
  std::string grammar = (fs::path(out_dir) / (stem + ".sg")).string();
  e.stages.push_back({"write", Since(t0),
                      fmt::format("{}: {} bytes, {} attrs, {} assets", grammar, e.emitted.text.size(), e.emitted.attrs,
                                  e.emitted.assets.size())});
  t0 = std::chrono::steady_clock::now();
  std::string why;
  // The placement form's derivation, for the massing form to be measured against.
  DeriveResult placed;
  const bool keep_placed = options.massing && options.massing_measure && !options.massing_force;
  if (!EvaluateFile(grammar, e.values, why, keep_placed ? &placed : nullptr)) {
    error = fmt::format("the written grammar `{}` does not derive (a bug in the extractor): {}", grammar, why);
    return false;
  }
  e.stages.push_back({"evaluate", Since(t0), FormatValues(e.values)});
  if (options.massing && !TryMassing(e, out_dir, stem, options, error, keep_placed ? &placed : nullptr)) return false;
  return true;
}

namespace {

// The triangles an emitted grammar's assets hold (what the round trip counts
// as stored).
size_t StoredTriangles(const EmitResult& r) {
  size_t n = 0;
  for (const AssetOut& a : r.assets) n += a.bytes.empty() ? a.mesh.triangle_count() : 0;
  return n;
}

Mesh ModelMesh(const Model& m) {
  Mesh mesh;
  mesh.materials.emplace_back();
  mesh.materials.back().name = "model";
  mesh.symbols.push_back(MeshSymbol{"Model", "Model", "", 0});
  mesh.symbol_instances.push_back(1);
  mesh.groups.push_back(MeshGroup{0, 0});
  for (const geo::Vec3& p : m.positions) {
    for (int k = 0; k < 3; ++k) mesh.positions.push_back(static_cast<float>(p[k]));
  }
  for (const auto& t : m.triangles) {
    for (uint32_t v : t) mesh.indices.push_back(v);
    mesh.triangle_group.push_back(0);
  }
  return mesh;
}

// One massing hypothesis (e.massing): written, derived, compared and
// extracted again. When kept, e's grammar, values and stage line are the
// massing form's (`before` opens the line); else `refused` says why, and
// the caller writes the placement form back.
bool TryOneMassing(Extraction& e, const std::string& out_dir, const std::string& stem, const ExtractOptions& options,
                   const DeriveResult* placed, std::chrono::steady_clock::time_point t0, const std::string& before,
                   std::string& refused, std::string& error) {
  const Model& m = e.model;
  const Massing& ms = e.massing;
  size_t items = 0, walls = 0;
  for (const MassingFace& f : ms.faces) {
    items += f.items.size();
    walls += f.walls.size() + f.shared_walls.size();
  }
  std::string found = fmt::format(
      "footprint {:.4g} x {:.4g}{} turned {:.4g} degrees, eave {:.4g}; {} wall parts, {} facade "
      "parts, roof {}{}, {} parts placed as they are",
      ms.lot.size.x, ms.lot.size.z, ms.outline.size() == 4 ? "" : fmt::format(" ({} corners)", ms.outline.size()),
      ms.lot.yaw, ms.lot.size.y, walls, items, RoofName(ms.roof),
      ms.roof == RoofKind::None || ms.roof == RoofKind::Flat ? "" : fmt::format(" {:.4g}", ms.roof_angle),
      ms.residual.size());
  EmitResult mass = EmitMassing(m, e.segmentation, e.discovery, options.params, stem, ms);
  if (!WriteGrammar(mass, out_dir, stem, error)) return false;
  std::string grammar = (fs::path(out_dir) / (stem + ".sg")).string();
  GrammarValues values;
  DeriveResult derived;
  std::string why;
  // The massing is a hypothesis: kept only when its derivation is the model.
  bool keep = EvaluateFile(grammar, values, why, &derived);
  Comparison cmp;
  if (keep && options.massing_measure) {
    CompareOptions co;
    co.samples = 20'000;
    keep = CompareMeshes(ModelMesh(m), derived.mesh, co, cmp, why);
  }
  const double chamfer = 100 * cmp.chamfer / std::max(cmp.diagonal, 1e-300),
               hausdorff = 100 * cmp.hausdorff / std::max(cmp.diagonal, 1e-300);
  // A roof that its operation makes within FitRoof's tolerance (a hand-made
  // hip whose ridge bends near a notch) may put the derivation as far from
  // the model as the roof lies from its parts, the mean a fifth of that;
  // only when those parts are the roof, area for area (not a roof that
  // takes the low plant standing on it).
  const bool roof_is_parts = ms.roof != RoofKind::None && std::fabs(ms.roof_cover - 1) <= kRoofCover;
  const double roof = roof_is_parts ? 100 * ms.roof_deviation / std::max(cmp.diagonal, 1e-300) : 0;
  const double max_hausdorff = std::max(kMassingHausdorff, kRoofSlack * roof),
               max_chamfer = std::max(kMassingChamfer, 0.2 * max_hausdorff);
  if (keep && !options.massing_force && (chamfer > max_chamfer || hausdorff > max_hausdorff)) {
    why = fmt::format("its derivation lies {:.3g}% (Chamfer) and {:.3g}% (Hausdorff) of the diagonal from the model", chamfer,
                      hausdorff);
    keep = false;
  }
  if (keep && placed && !options.massing_force && ms.outline.size() > 4) {
    // Over a polygon, no worse than the placement form: no more triangles
    // stored in assets, and the same colours where the surfaces are
    // coloured. (Not asked of a rectangle: some store a few more triangles
    // than the placement form and show the model's colours better.)
    const size_t stored = StoredTriangles(mass), placement = StoredTriangles(e.emitted);
    if (stored > placement) {
      why = fmt::format("its assets store {} triangles, the placement form's {}", stored, placement);
      keep = false;
    }
    CompareOptions co;
    co.samples = 20'000;
    co.color = true;
    Comparison colours;
    std::string colour_why;
    if (keep && CompareMeshes(placed->mesh, derived.mesh, co, colours, colour_why) && colours.has_color &&
        colours.color_within < kMassingColor) {
      why = fmt::format("{:.1f}% of its surface shows the placement form's colours (ΔE <= 2), under {:.0f}%",
                        100 * colours.color_within, 100 * kMassingColor);
      keep = false;
    }
  }
  if (keep && options.massing_again && !options.massing_force) {
    // And extracting that derivation must give the massing form again, with
    // the same values: a grammar that changes when its own output is
    // extracted would not survive the round trip's idempotence gate. The
    // derived parts are kept apart (one node per terminal instance), as the
    // model's were.
    std::error_code ec;
    static std::atomic<unsigned> checks{0};
    const fs::path again =
        fs::temp_directory_path() / fmt::format("splitgram-massing-{}-{}-{}", ::getpid(), checks++, stem);
    fs::create_directories(again, ec);
    ExportOptions instances;
    instances.instance_nodes = true;
    const std::string mesh = (again / "derived.glb").string();
    Extraction second;
    ExtractOptions inner = options;
    // The inner extraction only says whether the massing comes back and with
    // which values: it keeps whatever massing it finds (its geometry is the
    // derivation's, which was just compared).
    inner.massing_again = false;
    inner.massing_force = true;
    inner.massing_measure = false;
    inner.footprints = ms.footprint;
    inner.stem = stem;
    inner.load.up = "y";
    std::string inner_error;
    if (!WriteMesh(derived.mesh, mesh, MeshFormat::Glb, inner_error, instances) ||
        !Extract(mesh, (again / "out").string(), inner, second, inner_error)) {
      keep = false;
      why = "its derivation cannot be extracted again: " + inner_error;
    } else if (!second.massing_kept || second.massing.roof != ms.roof || !(second.values.alphabet == values.alphabet) ||
               !(second.values.nonterminals == values.nonterminals) || !(second.values.components == values.components) ||
               std::fabs(second.values.repetitions - values.repetitions) > 1e-9) {
      keep = false;
      why = fmt::format("extracting its derivation gives {} ({}; the massing form's: {})",
                        second.massing_kept ? "other values" : "the placement form", FormatValues(second.values),
                        FormatValues(values));
    }
    fs::remove_all(again, ec);
  }
  if (!keep) {
    refused = fmt::format("{}; not kept: {}", found, why);
    return true;
  }
  e.emitted = std::move(mass);
  e.values = values;
  e.massing_kept = true;
  e.stages.push_back(
      {"massing", Since(t0),
       fmt::format("{}{}; kept ({}): {} bytes, {} attrs, {} assets; {}", before, found,
                   options.massing_measure
                       ? fmt::format("derivation within {:.3g}% Chamfer, {:.3g}% Hausdorff", chamfer, hausdorff)
                       : std::string("derivation not compared"),
                   e.emitted.text.size(), e.emitted.attrs, e.emitted.assets.size(), FormatValues(e.values))});
  return true;
}

}  // namespace

bool TryMassing(Extraction& e, const std::string& out_dir, const std::string& stem, const ExtractOptions& options,
                std::string& error, const DeriveResult* placed) {
  auto t0 = std::chrono::steady_clock::now();
  std::vector<Massing> hypotheses =
      FindMassings(e.model, e.segmentation, e.discovery, options.params, options.footprints);
  if (!hypotheses[0].found) {
    e.massing = std::move(hypotheses[0]);
    e.stages.push_back({"massing", Since(t0), fmt::format("none ({}); the placement form is kept", e.massing.why)});
    return true;
  }
  // Each footprint in turn (a polygon before its rectangle) until one is kept.
  std::string refusals;
  for (Massing& ms : hypotheses) {
    e.massing = std::move(ms);
    std::string refused;
    if (!TryOneMassing(e, out_dir, stem, options, placed, t0, refusals, refused, error)) return false;
    if (e.massing_kept) return true;
    refusals += refused + "; then ";
  }
  if (!WriteGrammar(e.emitted, out_dir, stem, error)) return false;
  refusals.resize(refusals.size() - std::string("; then ").size());
  e.stages.push_back({"massing", Since(t0), refusals + "; the placement form is kept"});
  return true;
}

std::vector<double> LabelDeviations(const Model& m, const Segmentation& seg, const Discovery& d) {
  std::vector<double> out(d.rules.size(), 0);
  for (const Node& n : d.nodes) {
    if (n.component < 0 || n.label < 0) continue;
    const LabelRule& r = d.rules[static_cast<size_t>(n.label)];
    if (r.representative < 0) continue;
    int rep = d.nodes[static_cast<size_t>(r.representative)].component;
    if (rep < 0 || rep == n.component) continue;
    const Component& source = seg.components[static_cast<size_t>(rep)];
    const Component& target = seg.components[static_cast<size_t>(n.component)];
    double dev = CopyDeviation(m, source, target, n.frame);
    out[static_cast<size_t>(n.label)] = std::max(out[static_cast<size_t>(n.label)], dev);
  }
  return out;
}

std::string ExplainLabels(const Extraction& e) {
  const Discovery& d = e.discovery;
  std::vector<int> labels = ComponentLabels(e);
  std::map<int, std::vector<int>> members;
  for (size_t c = 0; c < labels.size(); ++c) members[labels[c]].push_back(static_cast<int>(c));
  std::string out = fmt::format("{:<24} {:>9} {:>10} {:>6} {:>12}  {}\n", "rule", "instances", "triangles", "kind",
                                "worst copy", "from parts");
  for (const auto& [label, comps] : members) {
    const LabelRule& r = d.rules[static_cast<size_t>(label)];
    size_t tris = 0;
    std::map<std::string, int> parts;
    for (int c : comps) {
      const Component& comp = e.segmentation.components[static_cast<size_t>(c)];
      tris += comp.triangles.size();
      std::string part = e.model.part_names[comp.main_part];
      size_t slash = part.rfind('/');
      ++parts[slash == std::string::npos ? part : part.substr(slash + 1)];
    }
    std::vector<std::pair<int, std::string>> top;
    for (const auto& [p, n] : parts) top.push_back({-n, p});
    std::sort(top.begin(), top.end());
    std::string from;
    for (size_t i = 0; i < top.size() && i < 3; ++i) {
      from += fmt::format("{}{} x{}", i ? ", " : "", top[i].second.empty() ? "(unnamed)" : top[i].second, -top[i].first);
    }
    if (top.size() > 3) from += fmt::format(", ... ({} parts)", top.size());
    double dev = static_cast<size_t>(label) < e.label_deviation.size() ? e.label_deviation[static_cast<size_t>(label)] : 0;
    out += fmt::format("{:<24} {:>9} {:>10} {:>6} {:>12.4g}  {}\n", r.name, comps.size(), tris, r.terminal() ? "Σ" : "N", dev,
                       from);
  }
  // The repetitions each rule places, in its representative's frame.
  out += fmt::format("\n{:<24} {:<24} {:>9}  {}\n", "rule", "places", "count", "step along axes");
  const char axis[3] = {'x', 'y', 'z'};
  for (int l : ReachableLabels(d)) {
    const LabelRule& r = d.rules[static_cast<size_t>(l)];
    for (const Pattern& p : r.patterns) {
      std::string step;
      for (int i = 0; i < p.dims; ++i) step += fmt::format("{}{} {:.5g}", i ? ", " : "", axis[p.axis[i]], p.step[i]);
      if (p.yaw_step != 0) step += fmt::format(", turning {:.5g}°", p.yaw_step);
      std::string count = p.dims == 2 ? fmt::format("{}x{}", p.count[0], p.count[1]) : fmt::format("{}", p.count[0]);
      out += fmt::format("{:<24} {:<24} {:>9}  {}\n", r.name, d.rules[static_cast<size_t>(p.label)].name, count, step);
    }
    if (!r.singles.empty()) out += fmt::format("{:<24} {:<24} {:>9}  single placements\n", r.name, "", r.singles.size());
  }
  return out;
}

Mesh LabelledMesh(const Extraction& e) {
  Mesh mesh;
  std::vector<int> labels = ComponentLabels(e);
  const Discovery& d = e.discovery;
  std::map<int, uint32_t> group_of;
  for (size_t c = 0; c < labels.size(); ++c) {
    int l = labels[c];
    if (!group_of.count(l)) {
      uint32_t g = static_cast<uint32_t>(mesh.groups.size());
      group_of[l] = g;
      const std::string& name = d.rules[static_cast<size_t>(l)].name;
      mesh.symbols.push_back(MeshSymbol{name, name, "", 0});
      mesh.symbol_instances.push_back(0);
      mesh.materials.emplace_back();
      mesh.materials.back().name = name;
      mesh.groups.push_back(MeshGroup{g, g});
    }
    uint32_t g = group_of[l];
    ++mesh.symbol_instances[g];
    for (uint32_t t : e.segmentation.components[c].triangles) {
      const auto& tri = e.model.triangles[t];
      geo::Vec3 p[3];
      for (int k = 0; k < 3; ++k) p[k] = ToFileFrame(e.model.positions[tri[k]], e.model.up);
      geo::Vec3 n = geo::Normalized(geo::Cross(p[1] - p[0], p[2] - p[0]));
      uint32_t base = static_cast<uint32_t>(mesh.positions.size() / 3);
      for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 3; ++j) {
          mesh.positions.push_back(static_cast<float>(p[k][j]));
          mesh.normals.push_back(static_cast<float>(n[j]));
        }
        mesh.indices.push_back(base + static_cast<uint32_t>(k));
      }
      mesh.triangle_group.push_back(g);
    }
  }
  return mesh;
}

std::vector<ClassReport> ReportClasses(const Extraction& e, const std::vector<std::string>& classes) {
  std::vector<int> labels = ComponentLabels(e);
  std::vector<ClassReport> out;
  for (const std::string& cls : classes) {
    ClassReport r;
    r.cls = cls;
    std::regex re;
    try {
      re = std::regex(cls);
    } catch (const std::regex_error&) {
      re = std::regex(std::regex_replace(cls, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)"));
    }
    std::map<int, int> in_class;  // label -> members of the class
    std::map<int, int> total;     // label -> all members
    // Element instances: the part path up to the segment that matched; each
    // element's largest component stands for it.
    std::map<std::string, std::pair<double, int>> elements;
    for (size_t c = 0; c < labels.size(); ++c) {
      const Component& comp = e.segmentation.components[c];
      const std::string& part = e.model.part_names[comp.main_part];
      ++total[labels[c]];
      std::smatch m;
      if (!std::regex_search(part, m, re)) continue;
      ++in_class[labels[c]];
      ++r.members;
      size_t end = part.find('/', static_cast<size_t>(m.position(0) + m.length(0)));
      std::string element = part.substr(0, end);
      auto& best = elements[element];
      if (comp.desc.area > best.first) best = {comp.desc.area, labels[c]};
    }
    r.labels = static_cast<int>(in_class.size());
    int best = -1;
    for (const auto& [l, n] : in_class) {
      if (n > r.largest) {
        r.largest = n;
        best = l;
      }
    }
    r.purity = best >= 0 ? static_cast<double>(r.largest) / total[best] : 0;
    std::set<int> element_labels;
    for (const auto& [name, v] : elements) element_labels.insert(v.second);
    r.elements = static_cast<int>(elements.size());
    r.element_labels = static_cast<int>(element_labels.size());
    out.push_back(r);
  }
  return out;
}

std::string FormatClassReport(const std::vector<ClassReport>& rs) {
  std::string out = fmt::format("{:<22} {:>10} {:>7} {:>14} {:>7} {:>9} {:>15}\n", "class", "components", "labels",
                                "largest label", "purity", "elements", "element labels");
  for (const ClassReport& r : rs) {
    out += fmt::format("{:<22} {:>10} {:>7} {:>14} {:>7.3f} {:>9} {:>15}\n", r.cls, r.members, r.labels, r.largest,
                       r.purity, r.elements, r.element_labels);
  }
  return out;
}

}  // namespace sg::extract

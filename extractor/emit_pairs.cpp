// Interleaved rows: two 1-D patterns of one label along one axis, as many
// members at one step, the second half a step on (the beams of a hall turned
// alternately, found as two patterns because their turns differ). Written as
// one floating repeat whose tile holds one of each, so a wider parent gets
// more pairs at the same spacing; as two patterns with their own margins they
// would grow apart.
#include "extractor/emit_builder.h"

namespace sg::extract::detail {

std::vector<int> Builder::Partners(const LabelRule& r, const Vec3& L, std::vector<double>& start) const {
  const size_t n = r.patterns.size();
  std::vector<int> partner(n, -1);
  start.assign(n, 0);
  const double ins = params_[ParamId::Ins];
  auto row = [](const Pattern& p) { return p.dims == 1 && std::fabs(p.yaw_step) <= 1e-9 && p.count[0] >= 2; };
  for (size_t i = 0; i < n; ++i) {
    const Pattern& a = r.patterns[i];
    if (partner[i] >= 0 || !row(a)) continue;
    for (size_t j = i + 1; j < n; ++j) {
      const Pattern& b = r.patterns[j];
      if (partner[j] >= 0 || !row(b) || b.label != a.label || b.axis[0] != a.axis[0] || b.count[0] != a.count[0]) continue;
      const int k = a.axis[0];
      const double s = a.step[0];
      if (std::fabs(b.step[0] - s) > ins * s) continue;
      const double ca = a.first.Centre()[k], cb = b.first.Centre()[k];
      if (std::fabs(std::fabs(cb - ca) - 0.5 * s) > ins * s) continue;
      // Each tile holds the lower member a quarter step in and the other
      // three quarters in.
      const double at = std::clamp(std::min(ca, cb) - 0.25 * s, 0.0, std::max(0.0, L[k] - a.count[0] * s));
      if (!TilesFit(L[k], a.count[0], s, ins, Tiny())) continue;
      partner[i] = static_cast<int>(j);
      partner[j] = static_cast<int>(i);
      start[i] = start[j] = at;
      break;
    }
  }
  return partner;
}

bool Builder::EmitPair(const LabelRule& parent, const Pattern& a, const Pattern& b, double start, const Follower& fa,
                       const Follower& fb, std::vector<ast::Element>& out) {
  const LabelRule& child = d_.rules[static_cast<size_t>(a.label)];
  const Vec3& L = ScopeOf(parent);
  const int k = a.axis[0];
  const std::string step_attr =
      AddAttr(Snake(child.name) + "_spacing_" + kAxisName[k], a.step[0],
              fmt::format("{} spacing along {} of the {} pairs in {}", child.name, kAxisName[k], a.count[0], parent.name));
  Vec3 tile_start;
  tile_start[k] = start;
  bool tiled[3] = {false, false, false};
  double step[3] = {0, 0, 0};
  tiled[k] = true;
  step[k] = a.step[0];
  std::vector<ast::Element> inner;
  inner.push_back(Push(TileBody(a, tile_start, tiled, step, L, fa, true)));
  inner.push_back(Push(TileBody(b, tile_start, tiled, step, L, fb, true)));
  ast::Element split;
  if (!TileSplit(k, L[k], start, a.count[0], a.step[0], step_attr, std::move(inner), split)) return false;
  out.push_back(Push(Vec(std::move(split))));
  return true;
}

}  // namespace sg::extract::detail

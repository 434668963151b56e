// The builder's expressions for children that follow a resized parent
// (attach.h): offsets and sizes against the parent's scope.
#include "extractor/emit_builder.h"

namespace sg::extract::detail {

ast::ExprPtr Builder::ShareNumber(double c) {
  auto e = ast::MakeNumber(c);
  e->text = fmt::format("{:.4f}", c);
  while (e->text.back() == '0') e->text.pop_back();
  if (e->text.back() == '.') e->text.pop_back();
  return e;
}

ast::ExprPtr Builder::Plus(ast::ExprPtr e, double d) const {
  d = Round(d);
  return d == 0 ? std::move(e) : Bin(d > 0 ? ast::Op::Add : ast::Op::Sub, std::move(e), Num(std::fabs(d)));
}

ast::ExprPtr Builder::Offset(int k, double o, double c, double L, bool linear) const {
  if (L <= Tiny()) return Num(o);
  if (linear) {
    // A scaled axis: the share is o / L inside the scope (0 before it, 1 beyond).
    if (o > 0 && o < L) return Round(o) == 0 ? Num(0) : Bin(ast::Op::Div, Bin(ast::Op::Mul, ScopeSize(k), Num(o)), Num(L));
    c = o <= 0 ? 0 : 1;
  }
  c = std::round(c * 1e4) / 1e4;
  if (c == 0) return Num(o);
  if (c == 1) return Plus(ScopeSize(k), o - L);
  if (c == 0.5) return Plus(Bin(ast::Op::Div, ScopeSize(k), Num(2)), o - 0.5 * L);
  return Plus(Bin(ast::Op::Mul, ScopeSize(k), ShareNumber(c)), o - L * c);
}

ast::ExprPtr Builder::SizeAlong(int k, double size, double dc, double L, bool linear) const {
  // On a scaled axis the part inside the scope scales and an overhang keeps its size.
  if (linear && Round(dc * L - L) != 0) {
    const double inside = dc * L;
    if (Round(inside) == 0) return nullptr;
    return Plus(Bin(ast::Op::Div, Bin(ast::Op::Mul, ScopeSize(k), Num(inside)), Num(L)), size - inside);
  }
  dc = std::round(dc * 1e4) / 1e4;
  if (dc == 0) return nullptr;
  if (dc == 1) return Plus(ScopeSize(k), size - L);
  return Plus(Bin(ast::Op::Mul, ScopeSize(k), ShareNumber(dc)), size - L * dc);
}

double Builder::RigidShare(const AxisMap& m, double lo, double hi, double L) {
  if (!m.crowded()) return m.Share(0.5 * (lo + hi));
  const double start = lo, end = L - hi;
  if (std::fabs(start - end) <= 2e-3 * L) return 0.5;
  return end < start ? 1 : 0;
}

void Builder::Follow(const std::array<AxisMap, 3>& maps, const Vec3& L, const Box6& b, const Vec3& o, double yaw,
                     const Vec3& size, const Axes& stretch, const bool skip[3], std::vector<ast::ExprPtr>& t,
                     std::array<ast::ExprPtr, 3>& sizes) const {
  for (int k = 0; k < 3; ++k) {
    if (skip && skip[k]) continue;
    const AxisMap& m = maps[static_cast<size_t>(k)];
    const double lo = b[static_cast<size_t>(k)], hi = b[static_cast<size_t>(3 + k)];
    if (!stretch[static_cast<size_t>(k)]) {
      t.push_back(Offset(k, o[k], RigidShare(m, lo, hi, L[k]), L[k], false));
      continue;
    }
    t.push_back(Offset(k, o[k], m.Share(std::clamp(o[k], lo, hi)), L[k], m.linear()));
    // On a scaled axis the share of the span inside the scope, exactly.
    const double dc = m.linear() ? (std::min(hi, L[k]) - std::max(lo, 0.0)) / L[k] : m.Share(hi) - m.Share(lo);
    const int own = OwnAxis(yaw, k, kStretchTurn);
    if (own >= 0) sizes[static_cast<size_t>(own)] = SizeAlong(k, size[own], dc, L[k], m.linear());
  }
}

}  // namespace sg::extract::detail

#include "driver/lots.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>

#include "compiler/check/check.h"

namespace sg {

namespace {

// Arithmetic over numbers and attr names: + - * / and parentheses.
class CoordParser {
 public:
  CoordParser(const std::string& s, const AttrLookup& attrs) : s_(s), attrs_(attrs) {}

  bool Parse(double& out, std::string& error) {
    out = Sum();
    Skip();
    if (error_.empty() && pos_ != s_.size()) {
      error_ = fmt::format("unexpected `{}`", s_.substr(pos_));
    }
    if (!error_.empty()) {
      error = fmt::format("in coordinate `{}`: {}", s_, error_);
      return false;
    }
    if (!std::isfinite(out)) {
      error = fmt::format("coordinate `{}` is not a finite number", s_);
      return false;
    }
    return true;
  }

 private:
  void Skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  double Sum() {
    double v = Product();
    for (;;) {
      Skip();
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) {
        char op = s_[pos_++];
        double r = Product();
        v = op == '+' ? v + r : v - r;
      } else {
        return v;
      }
    }
  }
  double Product() {
    double v = Atom();
    for (;;) {
      Skip();
      if (pos_ < s_.size() && (s_[pos_] == '*' || s_[pos_] == '/')) {
        char op = s_[pos_++];
        double r = Atom();
        v = op == '*' ? v * r : v / r;
      } else {
        return v;
      }
    }
  }
  double Atom() {
    Skip();
    if (pos_ >= s_.size()) {
      if (error_.empty()) error_ = "expression ends early";
      return 0;
    }
    char c = s_[pos_];
    if (c == '-') {
      ++pos_;
      return -Atom();
    }
    if (c == '(') {
      ++pos_;
      double v = Sum();
      Skip();
      if (pos_ < s_.size() && s_[pos_] == ')') {
        ++pos_;
      } else if (error_.empty()) {
        error_ = "missing `)`";
      }
      return v;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      char* end = nullptr;
      double v = std::strtod(s_.c_str() + pos_, &end);
      pos_ = static_cast<size_t>(end - s_.c_str());
      return v;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t b = pos_;
      while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_' || s_[pos_] == '.')) ++pos_;
      std::string name = s_.substr(b, pos_ - b);
      for (const auto& [n, v] : attrs_) {
        if (n == name) return v;
      }
      if (error_.empty()) error_ = fmt::format("`{}` is not a numeric attr with a constant value", name);
      return 0;
    }
    if (error_.empty()) error_ = fmt::format("unexpected `{}`", c);
    return 0;
  }

  const std::string& s_;
  const AttrLookup& attrs_;
  size_t pos_ = 0;
  std::string error_;
};

}  // namespace

AttrLookup NumericAttrs(const ir::Program& program, const std::vector<std::pair<std::string, ir::Value>>& overrides) {
  AttrLookup lookup;
  for (const auto& [n, v] : overrides) {
    if (v.type == ir::Type::Float) lookup.emplace_back(n, v.num);
  }
  for (const ir::Attr& at : program.attrs) {
    if (at.init && at.init->op == ir::ExprOp::Const && at.init->constant.type == ir::Type::Float) {
      lookup.emplace_back(at.name, at.init->constant.num);
    }
  }
  return lookup;
}

StartShape DefaultLot() {
  StartShape s;
  s.footprint = {{0, 0, 0}, {10, 0, 0}, {10, 0, 10}, {0, 0, 10}};
  return s;
}

bool ParseLot(const std::string& text, const AttrLookup& attrs, std::vector<geo::Vec3>& out, std::string& error) {
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i >= text.size()) break;
    size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    std::string point = text.substr(i, j - i);
    i = j;
    size_t comma = point.find(',');
    if (comma == std::string::npos || point.find(',', comma + 1) != std::string::npos) {
      error = fmt::format("lot point `{}` is not `x,z`", point);
      return false;
    }
    double x = 0, z = 0;
    if (!CoordParser(point.substr(0, comma), attrs).Parse(x, error) ||
        !CoordParser(point.substr(comma + 1), attrs).Parse(z, error)) {
      return false;
    }
    out.push_back({x, 0, z});
  }
  if (out.size() < 3) {
    error = fmt::format("a lot needs at least 3 points, `{}` has {}", text, out.size());
    return false;
  }
  return true;
}

bool ParseScope(const std::string& text, geo::Vec3& out, std::string& error) {
  double v[3];
  int k = 0;
  size_t pos = 0;
  while (k < 3 && pos <= text.size()) {
    size_t x = text.find_first_of("xX", pos);
    std::string part = text.substr(pos, x == std::string::npos ? std::string::npos : x - pos);
    char* end = nullptr;
    v[k] = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(v[k]) || v[k] < 0) {
      error = fmt::format("`--scope {}` must be WxHxD with three non-negative numbers", text);
      return false;
    }
    ++k;
    if (x == std::string::npos) break;
    pos = x + 1;
  }
  if (k != 3) {
    error = fmt::format("`--scope {}` must be WxHxD with three non-negative numbers", text);
    return false;
  }
  out = {v[0], v[1], v[2]};
  return true;
}

std::optional<std::array<double, 3>> KnownScope(const std::string& scope) {
  geo::Vec3 v;
  std::string error;
  if (scope.empty() || !ParseScope(scope, v, error)) return std::nullopt;
  return std::array<double, 3>{v.x, v.y, v.z};
}

}  // namespace sg

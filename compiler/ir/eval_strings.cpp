// CGA's string, string-list and colour built-ins. A string list is one string
// whose items end in `;` ("a;b;c;"; a last item without one counts too), as in
// CityEngine's utility library. Positions count bytes from 0.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "compiler/ir/eval.h"

namespace sg::ir {

namespace {

EvalResult Ok(Value v) { return {std::move(v), {}}; }
EvalResult Fail(std::string msg) { return {Value::Float(0), std::move(msg)}; }

std::vector<std::string> ListItems(const std::string& list) {
  std::vector<std::string> items;
  size_t start = 0;
  while (start < list.size()) {
    size_t end = list.find(';', start);
    if (end == std::string::npos) end = list.size();
    items.push_back(list.substr(start, end - start));
    start = end + 1;
  }
  return items;
}

std::string JoinList(const std::vector<std::string>& items, size_t from = 0, size_t to = std::string::npos) {
  std::string out;
  for (size_t i = from; i < std::min(to, items.size()); ++i) out += items[i] + ";";
  return out;
}

// Position of the n-th (from 0) non-overlapping occurrence, or npos.
size_t FindNth(const std::string& s, const std::string& match, size_t n) {
  if (match.empty()) return std::string::npos;
  size_t at = s.find(match);
  for (size_t k = 0; k < n && at != std::string::npos; ++k) at = s.find(match, at + match.size());
  return at;
}

double Position(size_t at) { return at == std::string::npos ? -1.0 : static_cast<double>(at); }

size_t Clamp(double x, size_t hi) {
  if (!(x > 0)) return 0;
  return x >= static_cast<double>(hi) ? hi : static_cast<size_t>(x);
}

// Hue (degrees), saturation and value of a colour given as 0..1 components.
void ToHsv(const float rgb[3], double hsv[3]) {
  double r = rgb[0], g = rgb[1], b = rgb[2];
  double hi = std::max({r, g, b}), lo = std::min({r, g, b}), d = hi - lo;
  double h = 0;
  if (d > 0) {
    h = hi == r ? std::fmod((g - b) / d, 6.0) : hi == g ? (b - r) / d + 2 : (r - g) / d + 4;
    h *= 60;
    if (h < 0) h += 360;
  }
  hsv[0] = h;
  hsv[1] = hi > 0 ? d / hi : 0;
  hsv[2] = hi;
}

std::string FromHsv(double h, double s, double v) {
  double rgb[3];
  HsvToRgb(h, s, v, rgb);
  return ColorToHex(rgb[0], rgb[1], rgb[2]);
}

}  // namespace

bool IsStringBuiltin(BuiltinKind b) { return b >= BuiltinKind::Count && b <= BuiltinKind::IsOdd; }

EvalResult ApplyStringBuiltin(BuiltinKind b, const Value* a, size_t n) {
  const BuiltinInfo& info = InfoOf(b);
  for (size_t i = 0; i < n; ++i) {
    if (ArgKindAt(info.args, i) == 'v' && a[i].arr) {
      return Fail(fmt::format("argument {} of `{}` must be a single value, not {}", i + 1, info.name,
                              TypeName(a[i].type)));
    }
  }
  // Strings as CGA gives them: numbers and bools through str().
  auto s = [&](size_t i) { return i >= n ? std::string() : a[i].type == Type::String ? a[i].text() : a[i].ToString(); };
  auto x = [&](size_t i) { return i < n ? a[i].num : 0.0; };
  switch (b) {
    case BuiltinKind::Count: {
      std::string in = s(0), m = s(1);
      double count = 0;
      for (size_t at = FindNth(in, m, 0); at != std::string::npos; at = in.find(m, at + m.size())) ++count;
      return Ok(Value::Float(count));
    }
    case BuiltinKind::Find:
      return Ok(Value::Float(Position(FindNth(s(0), s(1), Clamp(x(2), std::string::npos)))));
    case BuiltinKind::Substring: {
      std::string in = s(0);
      size_t from = Clamp(x(1), in.size()), to = Clamp(x(2), in.size());
      return Ok(Value::String(to > from ? in.substr(from, to - from) : std::string()));
    }
    case BuiltinKind::Replace: {
      std::string in = s(0), from = s(1), to = s(2), out;
      if (from.empty()) return Ok(Value::String(in));
      size_t start = 0;
      for (size_t at = in.find(from); at != std::string::npos; at = in.find(from, start)) {
        out += in.substr(start, at - start) + to;
        start = at + from.size();
      }
      return Ok(Value::String(out + in.substr(start)));
    }
    case BuiltinKind::FindFirst:
      return Ok(Value::Float(Position(s(1).empty() ? std::string::npos : s(0).find(s(1)))));
    case BuiltinKind::FindLast:
      return Ok(Value::Float(Position(s(1).empty() ? std::string::npos : s(0).rfind(s(1)))));
    case BuiltinKind::GetPrefix: {
      std::string in = s(0);
      size_t at = s(1).empty() ? std::string::npos : in.find(s(1));
      return Ok(Value::String(at == std::string::npos ? in : in.substr(0, at)));
    }
    case BuiltinKind::GetSuffix: {
      std::string in = s(0), m = s(1);
      size_t at = m.empty() ? std::string::npos : in.rfind(m);
      return Ok(Value::String(at == std::string::npos ? in : in.substr(at + m.size())));
    }
    case BuiltinKind::GetRange: {
      std::string in = s(0), from = s(1), to = s(2);
      size_t start = from.empty() ? 0 : in.find(from);
      if (start == std::string::npos) return Ok(Value::String(""));
      start += from.size();
      size_t end = to.empty() ? std::string::npos : in.find(to, start);
      return Ok(Value::String(in.substr(start, end == std::string::npos ? std::string::npos : end - start)));
    }
    case BuiltinKind::ListSize:
      return Ok(Value::Float(static_cast<double>(ListItems(s(0)).size())));
    case BuiltinKind::ListItem: {
      auto items = ListItems(s(0));
      size_t i = Clamp(x(1), items.size());
      return Ok(Value::String(x(1) >= 0 && i < items.size() ? items[i] : std::string()));
    }
    case BuiltinKind::ListIndex: {
      auto items = ListItems(s(0));
      auto it = std::find(items.begin(), items.end(), s(1));
      return Ok(Value::Float(it == items.end() ? -1.0 : static_cast<double>(it - items.begin())));
    }
    case BuiltinKind::ListFirst:
    case BuiltinKind::ListLast: {
      auto items = ListItems(s(0));
      if (items.empty()) return Ok(Value::String(""));
      return Ok(Value::String(b == BuiltinKind::ListFirst ? items.front() : items.back()));
    }
    case BuiltinKind::ListAdd: {
      auto items = ListItems(s(0));
      for (std::string& item : ListItems(s(1))) items.push_back(std::move(item));
      return Ok(Value::String(JoinList(items)));
    }
    case BuiltinKind::ListRange: {
      auto items = ListItems(s(0));
      return Ok(Value::String(JoinList(items, Clamp(x(1), items.size()), Clamp(x(2), items.size()))));
    }
    case BuiltinKind::ListCount: {
      auto items = ListItems(s(0));
      return Ok(Value::Float(static_cast<double>(std::count(items.begin(), items.end(), s(1)))));
    }
    case BuiltinKind::ListRemove: {
      auto items = ListItems(s(0));
      items.erase(std::remove(items.begin(), items.end(), s(1)), items.end());
      return Ok(Value::String(JoinList(items)));
    }
    case BuiltinKind::ColorRGBToHex:
      return Ok(Value::String(ColorToHex(x(0), x(1), x(2))));
    case BuiltinKind::ColorHSVToHex:
      return Ok(Value::String(FromHsv(x(0), x(1), x(2))));
    case BuiltinKind::ColorHexToH:
    case BuiltinKind::ColorHexToS:
    case BuiltinKind::ColorHexToV: {
      float rgb[3];
      if (!ParseColor(s(0), rgb)) return Fail(fmt::format("`{}` is not a colour; write \"#rrggbb\"", s(0)));
      double hsv[3];
      ToHsv(rgb, hsv);
      return Ok(Value::Float(hsv[b == BuiltinKind::ColorHexToH ? 0 : b == BuiltinKind::ColorHexToS ? 1 : 2]));
    }
    case BuiltinKind::FileName:
    case BuiltinKind::FileBasename:
    case BuiltinKind::FileDirectory:
    case BuiltinKind::FileExtension: {
      std::string path = s(0);
      size_t slash = path.rfind('/');
      std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
      std::string name = path.substr(dir.size());
      size_t dot = name.rfind('.');
      if (b == BuiltinKind::FileName) return Ok(Value::String(name));
      if (b == BuiltinKind::FileDirectory) return Ok(Value::String(dir));
      if (b == BuiltinKind::FileExtension) return Ok(Value::String(dot == std::string::npos ? "" : name.substr(dot)));
      return Ok(Value::String(dot == std::string::npos ? name : name.substr(0, dot)));
    }
    case BuiltinKind::IsEven:
    case BuiltinKind::IsOdd: {
      double v = x(0);
      bool integer = std::isfinite(v) && std::floor(v) == v;
      bool even = integer && std::fmod(std::fabs(v), 2.0) == 0;
      return Ok(Value::Bool(b == BuiltinKind::IsEven ? even : integer && !even));
    }
    default:
      return Fail("unknown built-in");
  }
}

// An item of a string list drawn with u in [0, 1).
std::string ListPick(const std::string& list, double u) {
  auto items = ListItems(list);
  if (items.empty()) return std::string();
  return items[std::min(items.size() - 1, static_cast<size_t>(u * static_cast<double>(items.size())))];
}

void HsvToRgb(double h, double s, double v, double rgb[3]) {
  h = std::fmod(std::fmod(h, 360.0) + 360.0, 360.0);
  s = std::clamp(s, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0);
  double c = v * s, x = c * (1 - std::fabs(std::fmod(h / 60, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  int sector = static_cast<int>(h / 60) % 6;
  switch (sector) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  rgb[0] = r + m;
  rgb[1] = g + m;
  rgb[2] = b + m;
}

std::string ColorToHex(double r, double g, double b) {
  auto c = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  return fmt::format("#{:02x}{:02x}{:02x}", c(r), c(g), c(b));
}

}  // namespace sg::ir

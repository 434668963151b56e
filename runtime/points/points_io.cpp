// PLY, XYZ and PTS point clouds, read and written by hand (PCD goes through
// PCL in points_pcd.cpp). Every size a header declares is checked against the
// limits and against the bytes that follow before anything is allocated.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "runtime/export/export.h"
#include "runtime/points/point_cloud.h"

namespace sg::points {
namespace {
constexpr bool kBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;
}  // namespace

const PointCloud::Attribute* PointCloud::Find(const std::string& name) const {
  for (const Attribute& a : attributes)
    if (a.name == name) return &a;
  return nullptr;
}

PointCloud::Attribute& PointCloud::Add(const std::string& name) {
  for (Attribute& a : attributes)
    if (a.name == name) return a;
  attributes.push_back({name, std::vector<double>(xyz.size(), 0.0)});
  return attributes.back();
}

double CloudBounds::Diagonal() const {
  double s = 0;
  for (int k = 0; k < 3; ++k) s += double(max[k] - min[k]) * double(max[k] - min[k]);
  return std::sqrt(s);
}

CloudBounds BoundsOf(const std::vector<Point>& pts) {
  CloudBounds b;
  if (pts.empty()) return b;
  b.min = b.max = pts[0];
  for (const Point& p : pts)
    for (int k = 0; k < 3; ++k) {
      b.min[k] = std::min(b.min[k], p[k]);
      b.max[k] = std::max(b.max[k], p[k]);
    }
  return b;
}

CloudFormat CloudFormatOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".ply") return CloudFormat::Ply;
  if (ext == ".pcd") return CloudFormat::Pcd;
  if (ext == ".xyz") return CloudFormat::Xyz;
  if (ext == ".pts") return CloudFormat::Pts;
  return CloudFormat::Unknown;
}

namespace {

// A text cursor that knows its line and column, for messages.
struct Cursor {
  const std::string& text;
  size_t pos = 0;
  int line = 1;
  size_t line_start = 0;

  int Column() const { return int(pos - line_start) + 1; }
  bool AtEnd() const { return pos >= text.size(); }
  // Skips every kind of white space but newlines (a vertical tab or form
  // feed too: Token stops at them, so one left here would never be passed).
  void SkipBlanks() {
    while (pos < text.size() && text[pos] != '\n' && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  }
  // Skips all whitespace, counting lines.
  void SkipSpace() {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) {
      if (text[pos] == '\n') {
        ++line;
        line_start = pos + 1;
      }
      ++pos;
    }
  }
  std::string_view Token() {
    size_t start = pos;
    while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    return std::string_view(text).substr(start, pos - start);
  }
  void NextLine() {
    while (pos < text.size() && text[pos] != '\n') ++pos;
    if (pos < text.size()) {
      ++pos;
      ++line;
      line_start = pos;
    }
  }
};

bool ParseNumber(std::string_view s, double& v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size();
}

// ---------------------------------------------------------------- PLY

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool PlyTypeOf(std::string_view s, PlyType& t) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::I8},     {"int8", PlyType::I8},     {"uchar", PlyType::U8},    {"uint8", PlyType::U8},
      {"short", PlyType::I16},   {"int16", PlyType::I16},   {"ushort", PlyType::U16},  {"uint16", PlyType::U16},
      {"int", PlyType::I32},     {"int32", PlyType::I32},   {"uint", PlyType::U32},    {"uint32", PlyType::U32},
      {"float", PlyType::F32},   {"float32", PlyType::F32}, {"double", PlyType::F64},  {"float64", PlyType::F64}};
  for (const auto& [name, type] : kNames)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

size_t PlySize(PlyType t) {
  switch (t) {
    case PlyType::I8:
    case PlyType::U8: return 1;
    case PlyType::I16:
    case PlyType::U16: return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32: return 4;
    case PlyType::F64: return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::F32;
  bool list = false;
  PlyType count_type = PlyType::U8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
  int line = 0;
};

enum class PlyFormat { Ascii, BinaryLE, BinaryBE };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  size_t body = 0;  // byte offset of the data
  int body_line = 0;
};

bool ParsePlyHeader(const std::string& text, const std::string& name, PlyHeader& h, std::string& error) {
  Cursor c{text};
  auto fail = [&](int col, const std::string& what) {
    error = fmt::format("{}:{}:{}: {}", name, c.line, col, what);
    return false;
  };
  if (text.compare(0, 3, "ply") != 0 || (text.size() > 3 && !std::isspace(static_cast<unsigned char>(text[3]))))
    return fail(1, "not a PLY file: it does not start with `ply`");
  c.NextLine();
  bool have_format = false;
  for (;;) {
    if (c.AtEnd()) return fail(1, "the header has no `end_header`");
    c.SkipBlanks();
    int col = c.Column();
    std::string_view key = c.Token();
    if (key == "end_header") {
      c.NextLine();
      h.body = c.pos;
      h.body_line = c.line;
      break;
    }
    if (key.empty() || key == "comment" || key == "obj_info") {
      c.NextLine();
      continue;
    }
    std::vector<std::pair<std::string_view, int>> words;
    for (;;) {
      c.SkipBlanks();
      if (c.AtEnd() || c.text[c.pos] == '\n') break;
      int wc = c.Column();
      words.push_back({c.Token(), wc});
    }
    if (key == "format") {
      if (words.size() != 2) return fail(col, "`format` takes a format and a version (`format ascii 1.0`)");
      if (words[0].first == "ascii")
        h.format = PlyFormat::Ascii;
      else if (words[0].first == "binary_little_endian")
        h.format = PlyFormat::BinaryLE;
      else if (words[0].first == "binary_big_endian")
        h.format = PlyFormat::BinaryBE;
      else
        return fail(words[0].second, fmt::format("unknown PLY format `{}`", words[0].first));
      have_format = true;
    } else if (key == "element") {
      if (words.size() != 2) return fail(col, "`element` takes a name and a count");
      PlyElement e;
      e.name = std::string(words[0].first);
      auto [end, ec] = std::from_chars(words[1].first.data(), words[1].first.data() + words[1].first.size(), e.count);
      if (ec != std::errc() || end != words[1].first.data() + words[1].first.size())
        return fail(words[1].second, fmt::format("`{}` is not an element count", words[1].first));
      e.line = c.line;
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) return fail(col, "`property` before any `element`");
      PlyProperty p;
      size_t at = 0;
      if (!words.empty() && words[0].first == "list") {
        if (words.size() != 4) return fail(col, "`property list` takes a count type, an item type and a name");
        p.list = true;
        if (!PlyTypeOf(words[1].first, p.count_type))
          return fail(words[1].second, fmt::format("unknown PLY type `{}`", words[1].first));
        at = 2;
      } else if (words.size() != 2) {
        return fail(col, "`property` takes a type and a name");
      }
      if (!PlyTypeOf(words[at].first, p.type))
        return fail(words[at].second, fmt::format("unknown PLY type `{}`", words[at].first));
      p.name = std::string(words[at + 1].first);
      h.elements.back().props.push_back(std::move(p));
    } else {
      return fail(col, fmt::format("unknown PLY header line `{}`", key));
    }
    c.NextLine();
  }
  if (!have_format) {
    error = fmt::format("{}: the PLY header has no `format` line", name);
    return false;
  }
  return true;
}

template <typename T>
T LoadRaw(const char* p, bool swap) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if (swap) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

double LoadBinary(PlyType t, const char* p, bool swap) {
  switch (t) {
    case PlyType::I8: return double(static_cast<int8_t>(*p));
    case PlyType::U8: return double(static_cast<uint8_t>(*p));
    case PlyType::I16: return double(LoadRaw<int16_t>(p, swap));
    case PlyType::U16: return double(LoadRaw<uint16_t>(p, swap));
    case PlyType::I32: return double(LoadRaw<int32_t>(p, swap));
    case PlyType::U32: return double(LoadRaw<uint32_t>(p, swap));
    case PlyType::F32: return double(LoadRaw<float>(p, swap));
    case PlyType::F64: return LoadRaw<double>(p, swap);
  }
  return 0;
}

// Where each vertex property goes.
enum class Slot { X, Y, Z, NX, NY, NZ, R, G, B, Attribute, Skip };

struct VertexLayout {
  std::vector<Slot> slots;
  std::vector<int> attribute;  // index into PointCloud::attributes for Slot::Attribute
  bool normals = false, colors = false, color_float = false;
};

Slot SlotOf(const std::string& n) {
  if (n == "x") return Slot::X;
  if (n == "y") return Slot::Y;
  if (n == "z") return Slot::Z;
  if (n == "nx" || n == "normal_x") return Slot::NX;
  if (n == "ny" || n == "normal_y") return Slot::NY;
  if (n == "nz" || n == "normal_z") return Slot::NZ;
  if (n == "red" || n == "r" || n == "diffuse_red") return Slot::R;
  if (n == "green" || n == "g" || n == "diffuse_green") return Slot::G;
  if (n == "blue" || n == "b" || n == "diffuse_blue") return Slot::B;
  return Slot::Attribute;
}

bool MakeLayout(const PlyElement& v, const std::string& name, PointCloud& out, VertexLayout& layout,
                std::string& error) {
  int seen[9] = {};
  for (const PlyProperty& p : v.props) {
    Slot s = p.list ? Slot::Skip : SlotOf(p.name);
    if (s != Slot::Attribute && s != Slot::Skip) {
      if (seen[int(s)]++) {
        error = fmt::format("{}:{}: the vertex element has property `{}` twice", name, v.line, p.name);
        return false;
      }
    }
    if (s == Slot::R && (p.type == PlyType::F32 || p.type == PlyType::F64)) layout.color_float = true;
    layout.slots.push_back(s);
    layout.attribute.push_back(-1);
  }
  if (!seen[int(Slot::X)] || !seen[int(Slot::Y)] || !seen[int(Slot::Z)]) {
    error = fmt::format("{}:{}: the vertex element has no `x`, `y` and `z` properties", name, v.line);
    return false;
  }
  layout.normals = seen[int(Slot::NX)] && seen[int(Slot::NY)] && seen[int(Slot::NZ)];
  layout.colors = seen[int(Slot::R)] && seen[int(Slot::G)] && seen[int(Slot::B)];
  for (size_t k = 0; k < v.props.size(); ++k) {
    Slot& s = layout.slots[k];
    bool partial_normal = (s == Slot::NX || s == Slot::NY || s == Slot::NZ) && !layout.normals;
    bool partial_color = (s == Slot::R || s == Slot::G || s == Slot::B) && !layout.colors;
    if (partial_normal || partial_color) s = Slot::Attribute;
    if (s == Slot::Attribute) {
      out.attributes.push_back({v.props[k].name, {}});
      layout.attribute[k] = int(out.attributes.size()) - 1;
    }
  }
  return true;
}

// Stores one property value of point i.
void Store(PointCloud& out, const VertexLayout& layout, size_t k, size_t i, double v) {
  switch (layout.slots[k]) {
    case Slot::X: out.xyz[i][0] = float(v); break;
    case Slot::Y: out.xyz[i][1] = float(v); break;
    case Slot::Z: out.xyz[i][2] = float(v); break;
    case Slot::NX: out.normal[i][0] = float(v); break;
    case Slot::NY: out.normal[i][1] = float(v); break;
    case Slot::NZ: out.normal[i][2] = float(v); break;
    case Slot::R:
    case Slot::G:
    case Slot::B: {
      double c = layout.color_float ? v * 255.0 : v;
      if (!(c >= 0)) c = 0;  // NaN too
      out.color[i][int(layout.slots[k]) - int(Slot::R)] = uint8_t(std::lround(std::min(c, 255.0)));
      break;
    }
    case Slot::Attribute: out.attributes[size_t(layout.attribute[k])].values[i] = v; break;
    case Slot::Skip: break;
  }
}

// Checks coordinates and normalises normals; normals that cannot be
// normalised are dropped (to be estimated) with a warning, coordinates that
// are not finite refuse the file.
bool Finish(PointCloud& out, const std::string& name, std::vector<std::string>* warnings, std::string& error) {
  for (size_t i = 0; i < out.xyz.size(); ++i)
    for (float v : out.xyz[i])
      if (!std::isfinite(v)) {
        error = fmt::format("{}: point {} has a coordinate that is not a finite number", name, i);
        return false;
      }
  size_t bad = 0;
  for (Point& n : out.normal) {
    double l = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
    if (!(l > 1e-12) || !std::isfinite(l)) {
      ++bad;
      continue;
    }
    for (float& v : n) v = float(v / l);
  }
  if (bad) {
    out.normal.clear();
    if (warnings)
      warnings->push_back(fmt::format("{}: {} points have a zero or undefined normal; normals will be estimated", name, bad));
  }
  return true;
}

void Resize(PointCloud& out, const VertexLayout& layout, size_t n) {
  out.xyz.assign(n, Point{0, 0, 0});
  if (layout.normals) out.normal.assign(n, Point{0, 0, 0});
  if (layout.colors) out.color.assign(n, {0, 0, 0});
  for (auto& a : out.attributes) a.values.assign(n, 0.0);
}

bool ReadPlyAscii(const std::string& text, const std::string& name, const PlyHeader& h, size_t vertex_element,
                  const VertexLayout& layout, PointCloud& out, std::string& error) {
  Cursor c{text, h.body, h.body_line, h.body};
  for (size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    bool is_vertex = e == vertex_element;
    // An element with no properties has nothing to read, however many items
    // it declares (counting to 10^14 of them would hang).
    if (el.props.empty()) continue;
    for (uint64_t i = 0; i < el.count; ++i) {
      for (size_t k = 0; k < el.props.size(); ++k) {
        const PlyProperty& p = el.props[k];
        uint64_t items = 1;
        auto next = [&](double& v) {
          c.SkipSpace();
          if (c.AtEnd()) {
            error = fmt::format("{}:{}: the file ends inside element `{}` {} of {} (declared on line {})", name, c.line,
                                el.name, i, el.count, el.line);
            return false;
          }
          int col = c.Column();
          std::string_view tok = c.Token();
          if (!ParseNumber(tok, v)) {
            error = fmt::format("{}:{}:{}: `{}` is not a number (property `{}` of element `{}`)", name, c.line, col, tok,
                                p.name, el.name);
            return false;
          }
          return true;
        };
        double v = 0;
        if (p.list) {
          if (!next(v)) return false;
          if (!(v >= 0 && v <= 1e6)) {
            error = fmt::format("{}:{}: list length {} of property `{}` is out of range", name, c.line, v, p.name);
            return false;
          }
          items = uint64_t(v);
        }
        for (uint64_t j = 0; j < items; ++j) {
          if (!next(v)) return false;
          if (is_vertex && !p.list) Store(out, layout, k, size_t(i), v);
        }
      }
    }
    if (is_vertex) return true;  // later elements (faces) are not needed
  }
  return true;
}

bool ReadPlyBinary(const std::string& bytes, const std::string& name, const PlyHeader& h, size_t vertex_element,
                   const VertexLayout& layout, PointCloud& out, std::string& error) {
  bool swap = (h.format == PlyFormat::BinaryBE) != kBigEndian;
  size_t pos = h.body;
  for (size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    bool is_vertex = e == vertex_element;
    bool fixed = std::none_of(el.props.begin(), el.props.end(), [](const PlyProperty& p) { return p.list; });
    if (fixed) {
      size_t stride = 0;
      for (const PlyProperty& p : el.props) stride += PlySize(p.type);
      if (stride && el.count > (bytes.size() - pos) / stride) {
        error = fmt::format("{}:{}: element `{}` declares {} items of {} bytes, but only {} bytes follow", name, el.line,
                            el.name, el.count, stride, bytes.size() - pos);
        return false;
      }
      if (!is_vertex) {
        pos += size_t(el.count) * stride;
        continue;
      }
    }
    for (uint64_t i = 0; i < el.count; ++i) {
      for (size_t k = 0; k < el.props.size(); ++k) {
        const PlyProperty& p = el.props[k];
        uint64_t items = 1;
        if (p.list) {
          size_t cs = PlySize(p.count_type);
          if (bytes.size() - pos < cs) goto truncated;
          double n = LoadBinary(p.count_type, bytes.data() + pos, swap);
          pos += cs;
          if (!(n >= 0) || n > double(bytes.size() - pos) / double(PlySize(p.type))) goto truncated;
          items = uint64_t(n);
        }
        size_t s = PlySize(p.type);
        if ((bytes.size() - pos) / s < items) goto truncated;
        if (is_vertex && !p.list) Store(out, layout, k, size_t(i), LoadBinary(p.type, bytes.data() + pos, swap));
        pos += size_t(items) * s;
      }
      continue;
    truncated:
      error = fmt::format("{}: the file ends inside element `{}` {} of {} (declared on line {})", name, el.name, i,
                          el.count, el.line);
      return false;
    }
    if (is_vertex) return true;
  }
  return true;
}

bool ReadPly(const std::string& bytes, const std::string& name, PointCloud& out, std::string& error,
             const CloudLimits& limits) {
  PlyHeader h;
  if (!ParsePlyHeader(bytes, name, h, error)) return false;
  size_t vertex = h.elements.size();
  for (size_t e = 0; e < h.elements.size(); ++e)
    if (h.elements[e].name == "vertex") vertex = e;
  if (vertex == h.elements.size()) {
    error = fmt::format("{}: the PLY header declares no `vertex` element", name);
    return false;
  }
  const PlyElement& v = h.elements[vertex];
  if (v.count > limits.max_points) {
    error = fmt::format("{}:{}: {} points is over the limit of {}", name, v.line, v.count, limits.max_points);
    return false;
  }
  // An ASCII point takes at least two bytes per property ("0 "): a count the
  // body cannot hold is refused before the arrays are sized to it.
  if (h.format == PlyFormat::Ascii && v.count > (bytes.size() - h.body) / std::max<size_t>(2, 2 * v.props.size()) + 1) {
    error = fmt::format("{}:{}: the header declares {} points, more than the {} bytes after it can hold", name, v.line,
                        v.count, bytes.size() - h.body);
    return false;
  }
  VertexLayout layout;
  if (!MakeLayout(v, name, out, layout, error)) return false;
  if (h.format != PlyFormat::Ascii) {
    size_t stride = 0;
    for (const PlyProperty& p : v.props) stride += p.list ? PlySize(p.count_type) : PlySize(p.type);
    if (stride && v.count > (bytes.size() - h.body) / stride) {
      error = fmt::format("{}:{}: the header declares {} points of at least {} bytes, but only {} bytes follow", name,
                          v.line, v.count, stride, bytes.size() - h.body);
      return false;
    }
  }
  Resize(out, layout, size_t(v.count));
  return h.format == PlyFormat::Ascii ? ReadPlyAscii(bytes, name, h, vertex, layout, out, error)
                                      : ReadPlyBinary(bytes, name, h, vertex, layout, out, error);
}

// ---------------------------------------------------------------- XYZ and PTS

// Rows of numbers, one point per line, all with one column count. Lines that
// are empty or start with `#` or `//` are skipped; a PTS file may start with
// its point count.
bool ReadColumns(const std::string& text, const std::string& name, bool pts, std::vector<double>& values,
                 size_t& columns, std::string& error, const CloudLimits& limits) {
  Cursor c{text};
  columns = 0;
  bool first = true;
  std::vector<double> row;
  while (!c.AtEnd()) {
    c.SkipBlanks();
    if (c.AtEnd()) break;
    char ch = text[c.pos];
    if (ch == '\n' || ch == '#' || (ch == '/' && c.pos + 1 < text.size() && text[c.pos + 1] == '/')) {
      c.NextLine();
      continue;
    }
    row.clear();
    int line = c.line;
    while (!c.AtEnd() && text[c.pos] != '\n') {
      int col = c.Column();
      // A number runs to the next blank or comma.
      size_t start = c.pos;
      while (c.pos < text.size() && text[c.pos] != ',' && !std::isspace(static_cast<unsigned char>(text[c.pos]))) ++c.pos;
      std::string_view tok = std::string_view(text).substr(start, c.pos - start);
      double v;
      if (!ParseNumber(tok, v)) {
        error = fmt::format("{}:{}:{}: `{}` is not a number", name, line, col, tok);
        return false;
      }
      row.push_back(v);
      c.SkipBlanks();
      if (!c.AtEnd() && text[c.pos] == ',') {
        ++c.pos;
        c.SkipBlanks();
      }
    }
    c.NextLine();
    if (pts && first && row.size() == 1) {  // the point count
      first = false;
      if (!(row[0] >= 0) || row[0] > double(limits.max_points)) {
        error = fmt::format("{}:{}: a count of {} points is over the limit of {}", name, line, row[0], limits.max_points);
        return false;
      }
      continue;
    }
    first = false;
    if (columns == 0) {
      if (row.size() < 3) {
        error = fmt::format("{}:{}: a point needs at least 3 numbers (x y z), this line has {}", name, line, row.size());
        return false;
      }
      columns = row.size();
    } else if (row.size() != columns) {
      error = fmt::format("{}:{}: this line has {} numbers where the lines before it have {}", name, line, row.size(),
                          columns);
      return false;
    }
    if (values.size() / columns >= limits.max_points) {
      error = fmt::format("{}:{}: more than {} points, the limit", name, line, limits.max_points);
      return false;
    }
    values.insert(values.end(), row.begin(), row.end());
  }
  if (columns == 0) {
    error = fmt::format("{}: the file holds no point", name);
    return false;
  }
  return true;
}

bool AllUnit(const std::vector<double>& v, size_t columns, size_t at) {
  for (size_t i = 0; i + columns <= v.size(); i += columns) {
    double l = std::sqrt(v[i + at] * v[i + at] + v[i + at + 1] * v[i + at + 1] + v[i + at + 2] * v[i + at + 2]);
    if (!(l > 0.5 && l < 1.5)) return false;
  }
  return true;
}

bool AllBytes(const std::vector<double>& v, size_t columns, size_t at) {
  for (size_t i = 0; i + columns <= v.size(); i += columns)
    for (size_t k = at; k < at + 3; ++k)
      if (!(v[i + k] >= 0 && v[i + k] <= 255 && v[i + k] == std::floor(v[i + k]))) return false;
  return true;
}

// XYZ: x y z, then nx ny nz when those are unit vectors (CGAL's and
// Meshlab's .xyz), or r g b when they are bytes; other columns become
// attributes c3, c4, .... PTS (Leica): x y z [intensity] [r g b].
bool ReadTable(const std::string& text, const std::string& name, bool pts, PointCloud& out, std::string& error,
               const CloudLimits& limits) {
  std::vector<double> v;
  size_t columns = 0;
  if (!ReadColumns(text, name, pts, v, columns, error, limits)) return false;
  size_t n = v.size() / columns;
  out.xyz.resize(n);
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out.xyz[i][k] = float(v[i * columns + k]);
  std::vector<bool> used(columns, false);
  used[0] = used[1] = used[2] = true;
  size_t rgb_at = 0, normal_at = 0;
  if (pts) {
    if (columns == 4 || columns == 7) out.Add("intensity");
    if (columns == 6 || columns == 7) rgb_at = columns - 3;
    if (columns == 4 || columns == 7) {
      for (size_t i = 0; i < n; ++i) out.attributes.back().values[i] = v[i * columns + 3];
      used[3] = true;
    }
  } else if (columns >= 6) {
    if (AllUnit(v, columns, 3))
      normal_at = 3;
    else if (AllBytes(v, columns, 3))
      rgb_at = 3;
  }
  if (normal_at) {
    out.normal.resize(n);
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) out.normal[i][k] = float(v[i * columns + normal_at + k]);
    used[normal_at] = used[normal_at + 1] = used[normal_at + 2] = true;
  }
  if (rgb_at) {
    if (!AllBytes(v, columns, rgb_at)) {
      error = fmt::format("{}: columns {} to {} are not colours from 0 to 255", name, rgb_at + 1, rgb_at + 3);
      return false;
    }
    out.color.resize(n);
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) out.color[i][k] = uint8_t(v[i * columns + rgb_at + k]);
    used[rgb_at] = used[rgb_at + 1] = used[rgb_at + 2] = true;
  }
  for (size_t k = 0; k < columns; ++k) {
    if (used[k]) continue;
    PointCloud::Attribute& a = out.Add(fmt::format("c{}", k));
    for (size_t i = 0; i < n; ++i) a.values[i] = v[i * columns + k];
  }
  return true;
}

bool ReadFileBytes(const std::string& path, std::string& bytes, std::string& error, const CloudLimits& limits) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    error = fmt::format("{}: no such file", path);
    return false;
  }
  uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) {
    error = fmt::format("{}: cannot read: {}", path, ec.message());
    return false;
  }
  if (size > limits.max_bytes) {
    error = fmt::format("{}: {} bytes is over the limit of {}", path, size, limits.max_bytes);
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  bytes.resize(size_t(size));
  if (!in.read(bytes.data(), std::streamsize(size))) {
    error = fmt::format("{}: cannot read", path);
    return false;
  }
  return true;
}

}  // namespace

bool ReadPointCloudBytes(const std::string& bytes, const std::string& name, PointCloud& out, std::string& error,
                         const CloudLimits& limits) {
  out = PointCloud{};
  std::vector<std::string> warnings;
  bool ok = false;
  switch (CloudFormatOf(name)) {
    case CloudFormat::Ply: ok = ReadPly(bytes, name, out, error, limits); break;
    case CloudFormat::Xyz: ok = ReadTable(bytes, name, false, out, error, limits); break;
    case CloudFormat::Pts: ok = ReadTable(bytes, name, true, out, error, limits); break;
    case CloudFormat::Pcd:
      error = fmt::format("{}: PCD is read from a file (ReadPointCloud)", name);
      return false;
    case CloudFormat::Unknown:
      error = fmt::format("{}: not a point cloud format (PLY, PCD, XYZ or PTS)", name);
      return false;
  }
  if (ok && out.xyz.empty()) {
    error = fmt::format("{}: the file holds no point", name);
    ok = false;
  }
  if (ok) ok = Finish(out, name, &out.warnings, error);
  if (!ok) out = PointCloud{};
  return ok;
}

bool ReadPointCloud(const std::string& path, PointCloud& out, std::string& error, const CloudLimits& limits) {
  if (CloudFormatOf(path) == CloudFormat::Pcd) {
    out = PointCloud{};
    if (!ReadPcd(path, out, error, limits)) {
      out = PointCloud{};
      return false;
    }
    if (out.xyz.empty()) {
      error = fmt::format("{}: the file holds no point", path);
      return false;
    }
    return Finish(out, path, &out.warnings, error);
  }
  std::string bytes;
  if (!ReadFileBytes(path, bytes, error, limits)) return false;
  return ReadPointCloudBytes(bytes, path, out, error, limits);
}

bool IsPointCloudFile(const std::string& path) {
  switch (CloudFormatOf(path)) {
    case CloudFormat::Pcd:
    case CloudFormat::Xyz:
    case CloudFormat::Pts: return true;
    case CloudFormat::Unknown: return false;
    case CloudFormat::Ply: break;
  }
  std::ifstream in(path, std::ios::binary);
  std::string head(64 << 10, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  size_t end = head.find("end_header");
  if (end == std::string::npos) return false;
  head.resize(end + 10);
  PlyHeader h;
  std::string error;
  if (!ParsePlyHeader(head + "\n", path, h, error)) return false;
  bool vertices = false;
  for (const PlyElement& e : h.elements) {
    if (e.name == "vertex" && e.count > 0) vertices = true;
    if (e.name == "face" && e.count > 0) return false;
  }
  return vertices;
}

namespace {

std::string PlyName(const std::string& s) {
  std::string out;
  for (char ch : s) out += std::isspace(static_cast<unsigned char>(ch)) ? '_' : ch;
  return out.empty() ? "attribute" : out;
}

template <typename T>
void Append(std::string& b, T v) {
  char raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  if constexpr (kBigEndian) std::reverse(raw, raw + sizeof(T));
  b.append(raw, sizeof(T));
}

}  // namespace

bool WritePointCloud(const std::string& path, const PointCloud& cloud, std::string& error) {
  const size_t n = cloud.size();
  bool normals = cloud.normal.size() == n && n > 0, colors = cloud.color.size() == n && n > 0;
  std::string b = fmt::format("ply\nformat binary_little_endian 1.0\ncomment written by splitgram\nelement vertex {}\n", n);
  b += "property float x\nproperty float y\nproperty float z\n";
  if (normals) b += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) b += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& a : cloud.attributes) b += fmt::format("property double {}\n", PlyName(a.name));
  b += "end_header\n";
  size_t stride = 12 + (normals ? 12 : 0) + (colors ? 3 : 0) + 8 * cloud.attributes.size();
  b.reserve(b.size() + n * stride);
  for (size_t i = 0; i < n; ++i) {
    for (float v : cloud.xyz[i]) Append(b, v);
    if (normals)
      for (float v : cloud.normal[i]) Append(b, v);
    if (colors) b.append(reinterpret_cast<const char*>(cloud.color[i].data()), 3);
    for (const auto& a : cloud.attributes) Append(b, i < a.values.size() ? a.values[i] : 0.0);
  }
  return WriteFileAtomic(path, b, error);
}

}  // namespace sg::points

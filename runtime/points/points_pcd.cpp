// PCD through PCL's reader (ASCII, binary, binary_compressed). PCL sizes its
// buffer from the header before it reads a point, so the header is checked
// here first: the point count against the limits and, for binary data,
// against the bytes the file holds. This is the only file of the runtime that
// includes PCL.
#include <fmt/format.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "runtime/points/point_cloud.h"

namespace sg::points {
namespace {

struct PcdHeader {
  uint64_t points = 0;
  uint64_t stride = 0;  // bytes per point (SIZE × COUNT summed)
  std::string data;
  uint64_t data_offset = 0;
};

bool PreCheckPcd(const std::string& path, PcdHeader& h, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = fmt::format("{}: no such file", path);
    return false;
  }
  std::string line;
  std::vector<uint64_t> sizes, counts;
  uint64_t width = 0, height = 1;
  bool points_given = false;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n > 1000) break;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    auto numbers = [&](std::vector<uint64_t>& into) {
      std::string w;
      while (words >> w) {
        char* end = nullptr;
        unsigned long long v = std::strtoull(w.c_str(), &end, 10);
        if (!end || *end) {
          error = fmt::format("{}:{}: `{}` is not a count", path, n, w);
          return false;
        }
        into.push_back(v);
      }
      return true;
    };
    std::vector<uint64_t> v;
    if (key == "SIZE") {
      if (!numbers(sizes)) return false;
    } else if (key == "COUNT") {
      if (!numbers(counts)) return false;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (!numbers(v)) return false;
      if (v.size() != 1) {
        error = fmt::format("{}:{}: `{}` takes one number", path, n, key);
        return false;
      }
      if (key == "WIDTH") width = v[0];
      if (key == "HEIGHT") height = v[0];
      if (key == "POINTS") {
        h.points = v[0];
        points_given = true;
      }
    } else if (key == "DATA") {
      words >> h.data;
      h.data_offset = uint64_t(in.tellg());
      break;
    }
  }
  if (h.data.empty()) {
    error = fmt::format("{}: not a PCD file: no `DATA` line in its header", path);
    return false;
  }
  if (!points_given) {
    if (height && width > UINT64_MAX / height) {
      error = fmt::format("{}: WIDTH × HEIGHT overflows", path);
      return false;
    }
    h.points = width * height;
  }
  if (counts.empty()) counts.assign(sizes.size(), 1);
  if (counts.size() != sizes.size()) {
    error = fmt::format("{}: the header has {} SIZE entries and {} COUNT entries", path, sizes.size(), counts.size());
    return false;
  }
  for (size_t k = 0; k < sizes.size(); ++k) {
    if (sizes[k] > 8 || counts[k] > 1 << 16) {
      error = fmt::format("{}: field {} has size {} × count {}, out of range", path, k + 1, sizes[k], counts[k]);
      return false;
    }
    h.stride += sizes[k] * counts[k];
  }
  return true;
}

double FieldValue(const pcl::PCLPointCloud2& c, size_t i, const pcl::PCLPointField& f, size_t item = 0) {
  const uint8_t* p = c.data.data() + i * c.point_step + f.offset + item * pcl::getFieldSize(f.datatype);
  switch (f.datatype) {
#define SG_PCD_FIELD(E, T) \
  case pcl::PCLPointField::E: {  \
    T v;                          \
    std::memcpy(&v, p, sizeof v); \
    return double(v);             \
  }
    SG_PCD_FIELD(INT8, int8_t)
    SG_PCD_FIELD(UINT8, uint8_t)
    SG_PCD_FIELD(INT16, int16_t)
    SG_PCD_FIELD(UINT16, uint16_t)
    SG_PCD_FIELD(INT32, int32_t)
    SG_PCD_FIELD(UINT32, uint32_t)
    SG_PCD_FIELD(INT64, int64_t)
    SG_PCD_FIELD(UINT64, uint64_t)
    SG_PCD_FIELD(FLOAT32, float)
    SG_PCD_FIELD(FLOAT64, double)
#undef SG_PCD_FIELD
    default: return 0;
  }
}

// The checks before PCL reads: the file's size, and the header's point count
// against the limits and the bytes the file holds.
bool CheckPcd(const std::string& path, std::string& error, const CloudLimits& limits) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    error = fmt::format("{}: no such file", path);
    return false;
  }
  uint64_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec || file_bytes > limits.max_bytes) {
    error = ec ? fmt::format("{}: cannot read: {}", path, ec.message())
               : fmt::format("{}: {} bytes is over the limit of {}", path, file_bytes, limits.max_bytes);
    return false;
  }
  PcdHeader h;
  if (!PreCheckPcd(path, h, error)) return false;
  if (h.points > limits.max_points) {
    error = fmt::format("{}: {} points is over the limit of {}", path, h.points, limits.max_points);
    return false;
  }
  if (h.data == "binary" && h.stride && h.points > (file_bytes - std::min(file_bytes, h.data_offset)) / h.stride) {
    error = fmt::format("{}: the header declares {} points of {} bytes, but only {} bytes follow it", path, h.points,
                        h.stride, file_bytes - std::min(file_bytes, h.data_offset));
    return false;
  }
  if (h.data == "ascii" && h.points > file_bytes) {
    error = fmt::format("{}: the header declares {} points, more than the file's {} bytes can hold", path, h.points,
                        file_bytes);
    return false;
  }
  return true;
}

}  // namespace

bool ReadPcd(const std::string& path, PointCloud& out, std::string& error, const CloudLimits& limits) {
  if (!CheckPcd(path, error, limits)) return false;
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 c;
  pcl::PCDReader reader;
  int status = -1;
  try {
    status = reader.read(path, c);
  } catch (const std::exception& e) {
    error = fmt::format("{}: not a readable PCD file: {}", path, e.what());
    return false;
  }
  if (status < 0 || uint64_t(c.width) * c.height > limits.max_points ||
      c.data.size() < uint64_t(c.width) * c.height * c.point_step) {
    error = fmt::format("{}: not a readable PCD file", path);
    return false;
  }
  const size_t n = size_t(c.width) * c.height;
  const pcl::PCLPointField *x = nullptr, *y = nullptr, *z = nullptr, *nx = nullptr, *ny = nullptr, *nz = nullptr,
                           *rgb = nullptr;
  for (const auto& f : c.fields) {
    if (f.offset + uint64_t(pcl::getFieldSize(f.datatype)) * std::max<uint32_t>(1, f.count) > c.point_step) {
      error = fmt::format("{}: field `{}` lies outside the point", path, f.name);
      return false;
    }
    if (f.name == "x") x = &f;
    else if (f.name == "y") y = &f;
    else if (f.name == "z") z = &f;
    else if (f.name == "normal_x") nx = &f;
    else if (f.name == "normal_y") ny = &f;
    else if (f.name == "normal_z") nz = &f;
    else if ((f.name == "rgb" || f.name == "rgba") && pcl::getFieldSize(f.datatype) == 4) rgb = &f;
  }
  if (!x || !y || !z) {
    error = fmt::format("{}: the PCD file has no `x`, `y` and `z` fields", path);
    return false;
  }
  out.xyz.resize(n);
  bool normals = nx && ny && nz;
  if (normals) out.normal.resize(n);
  if (rgb) out.color.resize(n);
  // Points a scanner could not measure are NaN in organised clouds: they are
  // skipped, not refused.
  size_t kept = 0;
  std::vector<size_t> index(n);
  for (size_t i = 0; i < n; ++i) {
    Point p{float(FieldValue(c, i, *x)), float(FieldValue(c, i, *y)), float(FieldValue(c, i, *z))};
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    index[kept] = i;
    out.xyz[kept] = p;
    if (normals) out.normal[kept] = {float(FieldValue(c, i, *nx)), float(FieldValue(c, i, *ny)), float(FieldValue(c, i, *nz))};
    if (rgb) {
      uint32_t packed;
      std::memcpy(&packed, c.data.data() + i * c.point_step + rgb->offset, 4);
      out.color[kept] = {uint8_t(packed >> 16), uint8_t(packed >> 8), uint8_t(packed)};
    }
    ++kept;
  }
  out.xyz.resize(kept);
  if (normals) out.normal.resize(kept);
  if (rgb) out.color.resize(kept);
  if (kept < n) out.warnings.push_back(fmt::format("{}: {} points without finite coordinates were skipped", path, n - kept));
  for (const auto& f : c.fields) {
    if (&f == x || &f == y || &f == z || &f == nx || &f == ny || &f == nz || &f == rgb || f.name == "_") continue;
    uint32_t items = std::max<uint32_t>(1, f.count);
    for (uint32_t item = 0; item < items && item < 16; ++item) {
      PointCloud::Attribute& a = out.Add(items == 1 ? f.name : fmt::format("{}_{}", f.name, item));
      a.values.resize(kept);
      for (size_t k = 0; k < kept; ++k) a.values[k] = FieldValue(c, index[k], f, item);
    }
  }
  return true;
}

}  // namespace sg::points

#include "runtime/mesh/texture.h"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace sg {

namespace {

bool SizeOk(int64_t w, int64_t h, int64_t max_texels, std::string& error) {
  if (w <= 0 || h <= 0 || w > kMaxTextureSide || h > kMaxTextureSide || w * h > max_texels) {
    error = fmt::format("the image is {}x{} texels, beyond the limit of {} a side and {} in all", w, h,
                        kMaxTextureSide, max_texels);
    return false;
  }
  return true;
}

uint32_t Be16(const uint8_t* p) { return (uint32_t{p[0]} << 8) | p[1]; }
uint32_t Be32(const uint8_t* p) { return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3]; }

// SGI image (the .rgb of IRIX and of FlightGear's scenery): a 512-byte header,
// then each channel's rows bottom to top, verbatim or run-length encoded
// (Haeberli, "The SGI Image File Format", version 1.00). 8 bits per channel.
bool DecodeSgi(const std::string& bytes, TextureImage& out, std::string& error, int64_t max_texels) {
  const auto* d = reinterpret_cast<const uint8_t*>(bytes.data());
  const size_t n = bytes.size();
  if (n < 512) {
    error = "the SGI image is shorter than its header";
    return false;
  }
  const int storage = d[2], bpc = d[3];
  const int64_t w = Be16(d + 6), h = Be16(d + 8), channels = Be16(d + 4) < 3 ? 1 : Be16(d + 10);
  if (bpc != 1) {
    error = "the SGI image has 16-bit channels, which are not read";
    return false;
  }
  if (channels < 1 || channels > 4) {
    error = fmt::format("the SGI image has {} channels (1 to 4 are read)", channels);
    return false;
  }
  if (!SizeOk(w, h, max_texels, error)) return false;
  std::vector<uint8_t> plane(static_cast<size_t>(w * h * channels), 0);
  auto row = [&](int64_t y, int64_t c) { return plane.data() + static_cast<size_t>((c * h + y) * w); };
  if (storage == 0) {
    if (n < 512 + plane.size()) {
      error = "the SGI image is cut short";
      return false;
    }
    std::memcpy(plane.data(), d + 512, plane.size());
  } else if (storage == 1) {
    const size_t rows = static_cast<size_t>(h * channels);
    if (n < 512 + 8 * rows) {
      error = "the SGI image's row tables are cut short";
      return false;
    }
    for (size_t r = 0; r < rows; ++r) {
      size_t at = Be32(d + 512 + 4 * r), len = Be32(d + 512 + 4 * rows + 4 * r);
      if (at > n || len > n - at) {
        error = "an SGI image row lies beyond the end of the file";
        return false;
      }
      uint8_t* dst = plane.data() + r * static_cast<size_t>(w);
      int64_t x = 0;
      for (size_t i = at; i < at + len;) {
        uint8_t c = d[i++];
        int64_t count = c & 0x7f;
        if (count == 0) break;
        if (x + count > w) {
          error = "an SGI image row runs past the image's width";
          return false;
        }
        if (c & 0x80) {
          if (i + static_cast<size_t>(count) > at + len) {
            error = "an SGI image row is cut short";
            return false;
          }
          std::memcpy(dst + x, d + i, static_cast<size_t>(count));
          i += static_cast<size_t>(count);
        } else {
          if (i >= at + len) {
            error = "an SGI image row is cut short";
            return false;
          }
          std::memset(dst + x, d[i++], static_cast<size_t>(count));
        }
        x += count;
      }
    }
  } else {
    error = fmt::format("the SGI image's storage is {} (0 and 1 are read)", storage);
    return false;
  }
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.rgba.assign(static_cast<size_t>(w * h * 4), 255);
  for (int64_t y = 0; y < h; ++y) {
    // SGI rows go bottom to top; ours top to bottom.
    uint8_t* dst = out.rgba.data() + static_cast<size_t>((h - 1 - y) * w * 4);
    for (int64_t x = 0; x < w; ++x) {
      uint8_t* px = dst + 4 * x;
      if (channels <= 2) {
        px[0] = px[1] = px[2] = row(y, 0)[x];
        if (channels == 2) px[3] = row(y, 1)[x];
      } else {
        for (int64_t c = 0; c < 3; ++c) px[c] = row(y, c)[x];
        if (channels == 4) px[3] = row(y, 3)[x];
      }
    }
  }
  return true;
}

void AppendBytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
}

double Linear(float c) {
  double v = std::clamp<double>(c, 0, 1);
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

std::array<double, 3> Lab(const std::array<float, 3>& rgb) {
  double r = Linear(rgb[0]), g = Linear(rgb[1]), b = Linear(rgb[2]);
  double x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
  double y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  double z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
  auto f = [](double t) { return t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116; };
  return {116 * f(y) - 16, 500 * (f(x) - f(y)), 200 * (f(y) - f(z))};
}

}  // namespace

bool DecodeImage(const std::string& bytes, TextureImage& out, std::string& error, int64_t max_texels) {
  if (bytes.size() >= 4 && static_cast<uint8_t>(bytes[0]) == 0x01 && static_cast<uint8_t>(bytes[1]) == 0xda) {
    return DecodeSgi(bytes, out, error, max_texels);
  }
  if (bytes.size() > static_cast<size_t>(INT32_MAX)) {
    error = "the image is larger than 2 GB";
    return false;
  }
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  int w = 0, h = 0, comp = 0;
  if (!stbi_info_from_memory(data, static_cast<int>(bytes.size()), &w, &h, &comp)) {
    const char* why = stbi_failure_reason();
    error = fmt::format("not an image that can be read ({})", why ? why : "unknown format");
    return false;
  }
  if (!SizeOk(w, h, max_texels, error)) return false;
  stbi_uc* px = stbi_load_from_memory(data, static_cast<int>(bytes.size()), &w, &h, &comp, 4);
  if (px == nullptr) {
    const char* why = stbi_failure_reason();
    error = fmt::format("the image cannot be decoded ({})", why ? why : "unknown reason");
    return false;
  }
  out.width = w;
  out.height = h;
  out.rgba.assign(px, px + static_cast<size_t>(w) * static_cast<size_t>(h) * 4);
  stbi_image_free(px);
  return true;
}

namespace {

// A file's bytes, or false with "cannot open `path`".
bool ReadBytes(const std::string& path, std::string& bytes, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = fmt::format("cannot open `{}`", path);
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  bytes = ss.str();
  return true;
}

}  // namespace

bool ReadImageFile(const std::string& path, TextureImage& out, std::string& error) {
  std::string bytes;
  if (!ReadBytes(path, bytes, error)) return false;
  std::string why;
  if (!DecodeImage(bytes, out, why)) {
    error = fmt::format("`{}`: {}", path, why);
    return false;
  }
  return true;
}

bool ImageFileSize(const std::string& path, int& width, int& height, std::string& error) {
  std::string bytes;
  if (!ReadBytes(path, bytes, error)) return false;
  int comp = 0;
  if (bytes.size() < static_cast<size_t>(INT32_MAX) &&
      stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()), &width,
                            &height, &comp)) {
    return true;
  }
  // Formats stb does not read (SGI): decoded, sizes checked as for textures.
  TextureImage image;
  std::string why;
  if (!DecodeImage(bytes, image, why)) {
    error = fmt::format("`{}`: {}", path, why);
    return false;
  }
  width = image.width;
  height = image.height;
  return true;
}

std::string EncodePng(const TextureImage& image) {
  std::string out;
  stbi_write_png_to_func(AppendBytes, &out, image.width, image.height, 4, image.rgba.data(), image.width * 4);
  return out;
}

const char* GltfMimeType(const std::string& bytes) {
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0) return "image/png";
  if (bytes.size() >= 3 && std::memcmp(bytes.data(), "\xff\xd8\xff", 3) == 0) return "image/jpeg";
  return nullptr;
}

std::array<float, 3> SampleTexture(const TextureImage& image, double u, double v) {
  if (image.width <= 0 || image.height <= 0 || !std::isfinite(u) || !std::isfinite(v)) return {1, 1, 1};
  // Texel centres at (i + 0.5) / w; row 0 of the image is v = 1.
  double x = (u - std::floor(u)) * image.width - 0.5;
  double y = (1 - (v - std::floor(v))) * image.height - 0.5;
  int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  double fx = x - x0, fy = y - y0;
  auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  std::array<float, 3> c{0, 0, 0};
  for (int dy = 0; dy < 2; ++dy) {
    for (int dx = 0; dx < 2; ++dx) {
      double wgt = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      const uint8_t* px =
          image.rgba.data() + 4 * (static_cast<size_t>(wrap(y0 + dy, image.height)) * image.width + wrap(x0 + dx, image.width));
      for (int k = 0; k < 3; ++k) c[k] += static_cast<float>(wgt * px[k] / 255.0);
    }
  }
  return c;
}

bool TextureBytes(const MeshMaterial& material, std::string& bytes, std::string& error) {
  if (material.texture_data && !material.texture_data->empty()) {
    bytes = *material.texture_data;
    return true;
  }
  if (material.texture.empty()) {
    error = "the material has no texture";
    return false;
  }
  std::ifstream in(material.texture, std::ios::binary);
  if (!in) {
    error = fmt::format("cannot open the texture `{}`", material.texture);
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  bytes = ss.str();
  return true;
}

std::shared_ptr<const TextureImage> TextureCache::Get(const MeshMaterial& material, std::string* error) {
  if (!material.textured()) return nullptr;
  std::lock_guard<std::mutex> lock(mutex_);
  const bool embedded = material.texture_data && !material.texture_data->empty();
  auto& table_entry = [&]() -> Entry& {
    if (embedded) return by_data_[material.texture_data.get()];
    return by_path_[material.texture];
  }();
  if (!table_entry.image && table_entry.error.empty()) {
    std::string bytes, why;
    auto image = std::make_shared<TextureImage>();
    if (TextureBytes(material, bytes, why) && DecodeImage(bytes, *image, why)) {
      table_entry.image = std::move(image);
    } else {
      table_entry.error = embedded ? why : fmt::format("`{}`: {}", material.texture, why);
    }
  }
  if (error != nullptr) *error = table_entry.error;
  return table_entry.image;
}

std::array<float, 3> MaterialColorAt(const MeshMaterial& material, const TextureImage* texture, double u, double v) {
  if (texture == nullptr) return material.color;
  std::array<float, 3> t = SampleTexture(*texture, u, v);
  return {material.color[0] * t[0], material.color[1] * t[1], material.color[2] * t[2]};
}

std::array<float, 3> MaterialColorAt(const MeshMaterial& material, const TextureImage* texture,
                                     const std::array<float, 6>& uv, double b, double c) {
  const double a = 1 - b - c;
  return MaterialColorAt(material, texture, a * uv[0] + b * uv[2] + c * uv[4], a * uv[1] + b * uv[3] + c * uv[5]);
}

std::array<float, 3> MeanTriangleColor(const MeshMaterial& material, const TextureImage* texture,
                                       const std::array<float, 6>& uv) {
  if (texture == nullptr) return material.color;
  std::array<double, 3> sum{0, 0, 0};
  int samples = 0;
  ForEachTrianglePoint(4, [&](double b, double c) {
    std::array<float, 3> t = MaterialColorAt(material, texture, uv, b, c);
    for (int k = 0; k < 3; ++k) sum[k] += t[k];
    ++samples;
  });
  return {static_cast<float>(sum[0] / samples), static_cast<float>(sum[1] / samples),
          static_cast<float>(sum[2] / samples)};
}

double DeltaE(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  std::array<double, 3> la = Lab(a), lb = Lab(b);
  return std::sqrt((la[0] - lb[0]) * (la[0] - lb[0]) + (la[1] - lb[1]) * (la[1] - lb[1]) +
                   (la[2] - lb[2]) * (la[2] - lb[2]));
}

}  // namespace sg

// Texture images of materials: decoding (PNG, JPEG, BMP, TGA through stb, and
// SGI's .rgb, which FlightGear's models use and stb does not read), sampling
// at a texture coordinate, and PNG encoding for glTF (which takes PNG and
// JPEG only). Images come from files a user gives, so decoding checks sizes
// before it allocates.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "runtime/mesh/mesh.h"

namespace sg {

struct TextureImage {
  int width = 0;
  int height = 0;
  // Row-major RGBA, 4 bytes per texel, top row first (as files store them).
  std::vector<uint8_t> rgba;
};

// Largest image decoded: 16384 texels a side and 64 M texels.
constexpr int kMaxTextureSide = 16384;
constexpr int64_t kMaxTextureTexels = int64_t{1} << 26;

// Decodes an encoded image (the bytes of a file); false with a reason. An
// image of more than `max_texels` is refused before it is decoded.
bool DecodeImage(const std::string& bytes, TextureImage& out, std::string& error, int64_t max_texels = kMaxTextureTexels);
// Reads and decodes an image file.
bool ReadImageFile(const std::string& path, TextureImage& out, std::string& error);
// PNG bytes of an image.
// An image file's width and height in pixels, from its header where stb reads it.
bool ImageFileSize(const std::string& path, int& width, int& height, std::string& error);

std::string EncodePng(const TextureImage& image);
// Whether encoded bytes are PNG or JPEG (what glTF may embed as they are).
const char* GltfMimeType(const std::string& bytes);

// The texel colour at (u, v), in [0, 1] sRGB, wrapping (glTF's and OBJ's
// default REPEAT); v = 0 is the bottom row, as texture coordinates count it.
// Bilinear between the four nearest texels.
std::array<float, 3> SampleTexture(const TextureImage& image, double u, double v);

// Decoded textures of materials, each read once (by path, or by the bytes a
// file embedded); thread-safe. A texture that cannot be read is remembered as
// missing, with its reason, and asked for again returns null.
class TextureCache {
 public:
  std::shared_ptr<const TextureImage> Get(const MeshMaterial& material, std::string* error = nullptr);

 private:
  struct Entry {
    std::shared_ptr<const TextureImage> image;
    std::string error;
  };
  std::mutex mutex_;
  std::unordered_map<std::string, Entry> by_path_;
  std::unordered_map<const std::string*, Entry> by_data_;
};

// The encoded bytes of a material's texture: what the file embedded, else the
// image file read from disk; false with a reason when there is none or it
// cannot be read.
bool TextureBytes(const MeshMaterial& material, std::string& bytes, std::string& error);

// A material's colour at a texture coordinate: its base colour times the
// texel colour when it has a texture that can be read, else the base colour.
std::array<float, 3> MaterialColorAt(const MeshMaterial& material, const TextureImage* texture, double u, double v);
// The same at the point of a triangle with barycentric weights (1 - b - c, b,
// c) of its corners, whose texture coordinates `uv` holds.
std::array<float, 3> MaterialColorAt(const MeshMaterial& material, const TextureImage* texture,
                                     const std::array<float, 6>& uv, double b, double c);

// Calls fn(b, c) for the steps * (steps + 1) / 2 points of a barycentric grid
// over a triangle, kept off its edges: b and c weigh its second and third
// corners, 1 - b - c its first (all three of the form (n + 1/3) / steps).
template <typename Fn>
void ForEachTrianglePoint(int steps, Fn fn) {
  for (int i = 0; i < steps; ++i) {
    for (int j = 0; i + j < steps; ++j) fn((i + 1.0 / 3) / steps, (j + 1.0 / 3) / steps);
  }
}

// The mean colour of a textured triangle: the texture sampled at 16 points
// spread over the triangle in texture space (barycentric grid), times the
// base colour. `uv` holds the three corners' coordinates.
std::array<float, 3> MeanTriangleColor(const MeshMaterial& material, const TextureImage* texture,
                                       const std::array<float, 6>& uv);

// CIE76 colour difference ΔE*ab between two sRGB colours (D65 white).
double DeltaE(const std::array<float, 3>& a, const std::array<float, 3>& b);

}  // namespace sg

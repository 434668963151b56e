// Shaded previews of meshes, with no GPU or display: Embree casts one ray per
// pixel through an orthographic camera; PNGs are written with stb. Used by
// `splitgram render` and, later, by the extractor's reports.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runtime/mesh/mesh.h"

namespace sg {

enum class View { Front, Side, Top, Iso };
enum class ColorBy { Material, Rule };

struct RenderOptions {
  View view = View::Iso;
  int width = 800;
  int height = 600;
  ColorBy color_by = ColorBy::Material;
  std::array<float, 3> background{1.0f, 1.0f, 1.0f};
  // The box (min x, y, z, max x, y, z) the camera frames; without it, the
  // mesh's bounding box. Two meshes rendered with one frame line up.
  std::optional<std::array<double, 6>> frame;
};

struct Image {
  int width = 0;
  int height = 0;
  // Row-major RGB, 3 bytes per pixel, top row first.
  std::vector<uint8_t> rgb;
};

// False with a reason when the mesh is empty or the sizes are unusable.
bool Render(const Mesh& mesh, const RenderOptions& options, Image& out, std::string& error);
// Encodes PNG and writes it atomically.
bool WritePng(const Image& image, const std::string& path, std::string& error);
// A distinct, stable colour for a name (for --color-by rule).
std::array<float, 3> ColorForName(const std::string& name);

}  // namespace sg

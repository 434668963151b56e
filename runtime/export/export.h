// Writers for derived meshes: OBJ (+MTL), PLY and glTF 2.0 (.gltf + .bin, or
// .glb), the glTF document built and serialised by tinygltf. Every file is written to a temporary name
// beside its target and renamed into place, so a failure never leaves a
// truncated file where a good one was expected.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "runtime/mesh/mesh.h"

namespace sg {

enum class MeshFormat { Obj, Ply, Gltf, Glb };

// The format named by a path's extension, if it is one we write.
std::optional<MeshFormat> FormatFromPath(const std::string& path);

struct ExportOptions {
  // One glTF node (one OBJ object) per terminal instance instead of one per
  // terminal symbol and material, so that touching copies stay apart when
  // the file is read again (extracting a derived mesh); PLY ignores it.
  bool instance_nodes = false;
  // Where a texture that cannot be read is reported (its material is written
  // with its colour only); null: not reported.
  std::vector<std::string>* warnings = nullptr;
  // glTF: where a material's texture is a file of its own, the URI (relative
  // to the glTF file) to refer to instead of embedding it; "" embeds it.
  std::function<std::string(const MeshMaterial&)> texture_uri;
  // Threads that format OBJ text (0: all cores); the bytes are the same for any number.
  int threads = 0;
};

// glTF and GLB stream their binary buffer straight from the mesh, so writing
// never holds a second copy of it. `.gltf` puts the buffer in a `.bin` beside it.
bool WriteMesh(const Mesh& mesh, const std::string& path, MeshFormat format, std::string& error,
               const ExportOptions& options = {});

// About how many bytes `WriteMesh` would write (for the output-size limit).
uint64_t EstimatedBytes(const Mesh& mesh, MeshFormat format);

// Writes bytes to path atomically (temporary file, then rename).
bool WriteFileAtomic(const std::string& path, const std::string& bytes, std::string& error);

}  // namespace sg

#include "runtime/interp/assets.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>

#include <fmt/format.h>

#include "runtime/city/cityjson.h"
#include "runtime/mesh/texture.h"

extern char** environ;

namespace sg {

namespace {

void Accumulate(const aiNode* node, const aiMatrix4x4& parent, const std::string& path, const aiScene* scene,
                IndexedMesh& out, std::string& error, bool& ok) {
  aiMatrix4x4 m = parent * node->mTransformation;
  std::string name = node->mName.length > 0 ? std::string(node->mName.C_Str()) : std::string();
  std::string here = path.empty() ? name : (name.empty() ? path : path + "/" + name);
  for (unsigned k = 0; k < node->mNumMeshes && ok; ++k) {
    unsigned mi = node->mMeshes[k];
    if (mi >= scene->mNumMeshes) continue;
    const aiMesh* mesh = scene->mMeshes[mi];
    std::string part = here;
    // The mesh's own name only where the node has none (glTF meshes of IFC
    // files are called `Meshes12`; the node says what the element is).
    if (part.empty() && mesh->mName.length > 0) part = mesh->mName.C_Str();
    uint32_t part_index = static_cast<uint32_t>(out.part_names.size());
    out.part_names.push_back(part);
    uint32_t base = static_cast<uint32_t>(out.positions.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      aiVector3D p = m * mesh->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        error = "a vertex coordinate is not a finite number";
        ok = false;
        return;
      }
      out.positions.push_back({p.x, p.y, p.z});
    }
    const aiVector3D* uv = mesh->HasTextureCoords(0) ? mesh->mTextureCoords[0] : nullptr;
    const uint32_t material = mesh->mMaterialIndex < scene->mNumMaterials ? mesh->mMaterialIndex : 0;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices < 3) continue;
      out.face_first.push_back(static_cast<uint32_t>(out.face_indices.size()));
      for (unsigned i = 0; i < face.mNumIndices; ++i) {
        unsigned idx = face.mIndices[i];
        if (idx >= mesh->mNumVertices) {
          error = "a face refers to a vertex that does not exist";
          ok = false;
          return;
        }
        out.face_indices.push_back(base + idx);
        float u = uv ? uv[idx].x : 0.0f, v = uv ? uv[idx].y : 0.0f;
        out.corner_uv.push_back(std::isfinite(u) ? u : 0.0f);
        out.corner_uv.push_back(std::isfinite(v) ? v : 0.0f);
      }
      out.face_part.push_back(part_index);
      out.face_material.push_back(material);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren && ok; ++c) Accumulate(node->mChildren[c], m, here, scene, out, error, ok);
}

// The scene's materials: base colour (glTF's base colour, else the diffuse
// colour), name and colour texture. A texture a file embeds travels as its
// encoded bytes (raw texels are encoded as PNG); a texture file's path is
// made absolute against the model's folder.
void ReadMaterials(const aiScene* scene, const std::string& path, IndexedMesh& out) {
  std::vector<bool> made_up;  // assimp's stand-in for a file that gives no material
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(path).parent_path();
  for (unsigned i = 0; i < std::max(1u, scene->mNumMaterials); ++i) {
    MeshMaterial m;
    m.color = {1, 1, 1};
    if (i >= scene->mNumMaterials) {
      out.materials.push_back(m);
      break;
    }
    const aiMaterial* mat = scene->mMaterials[i];
    aiString name;
    if (mat->Get(AI_MATKEY_NAME, name) == AI_SUCCESS) m.name = name.C_Str();
    // The material assimp makes up for a file that gives none.
    made_up.push_back(m.name == AI_DEFAULT_MATERIAL_NAME);
    aiColor4D c;
    if (mat->Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS || mat->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) {
      for (int k = 0; k < 3; ++k) m.color[k] = std::isfinite(c[k]) ? std::clamp(c[k], 0.0f, 1.0f) : 1.0f;
    }
    aiString tex;
    if (mat->GetTexture(aiTextureType_BASE_COLOR, 0, &tex) == AI_SUCCESS ||
        mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS) {
      if (const aiTexture* embedded = scene->GetEmbeddedTexture(tex.C_Str())) {
        if (embedded->mHeight == 0) {
          m.texture_data = std::make_shared<const std::string>(reinterpret_cast<const char*>(embedded->pcData),
                                                               embedded->mWidth);
        } else if (static_cast<uint64_t>(embedded->mWidth) * embedded->mHeight <= kMaxTextureTexels) {
          TextureImage img;
          img.width = static_cast<int>(embedded->mWidth);
          img.height = static_cast<int>(embedded->mHeight);
          for (uint64_t t = 0; t < static_cast<uint64_t>(img.width) * img.height; ++t) {
            const aiTexel& px = embedded->pcData[t];
            img.rgba.insert(img.rgba.end(), {px.r, px.g, px.b, px.a});
          }
          m.texture_data = std::make_shared<const std::string>(EncodePng(img));
        }
      } else if (tex.length > 0) {
        std::string rel = tex.C_Str();
        std::replace(rel.begin(), rel.end(), '\\', '/');
        std::error_code ec;
        fs::path p = fs::path(rel).is_absolute() ? fs::path(rel) : folder / rel;
        fs::path abs = fs::weakly_canonical(fs::absolute(p, ec), ec);
        m.texture = (ec ? p : abs).string();
      }
    }
    out.materials.push_back(std::move(m));
  }
  // Faces of a file with no material at all, or with assimp's made-up one,
  // have none: the shape's colour shows on them.
  for (uint32_t& f : out.face_material) {
    if (scene->mNumMaterials == 0 || (f < made_up.size() && made_up[f] && !out.materials[f].textured())) {
      f = IndexedMesh::kNoMaterial;
    }
  }
}

// The reader proper, run in the child process. Node transforms are applied
// here (what aiProcess_PreTransformVertices would do) so that each face keeps
// the path of the node it came from.
bool ReadWithAssimp(const std::string& path, IndexedMesh& out, std::string& error, const MeshLimits& limits) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    error = importer.GetErrorString();
    if (error.empty()) error = "the file could not be read as a mesh";
    return false;
  }
  uint64_t vertices = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) vertices += scene->mMeshes[m]->mNumVertices;
  if (vertices > limits.max_vertices) {
    error = fmt::format("it has {} vertices, more than the limit of {} (raise it with `--max-mesh-vertices`)",
                        vertices, limits.max_vertices);
    return false;
  }
  bool ok = true;
  aiMatrix4x4 identity;
  Accumulate(scene->mRootNode, identity, "", scene, out, error, ok);
  if (!ok) return false;
  ReadMaterials(scene, path, out);
  if (std::all_of(out.corner_uv.begin(), out.corner_uv.end(), [](float c) { return c == 0.0f; })) {
    out.corner_uv.clear();
  }
  if (out.face_first.empty()) {
    error = "the file has no faces";
    return false;
  }
  return true;
}

// The child's answer on the pipe: ok flag, then the error text or the mesh
// as length-prefixed arrays.
struct Writer {
  std::string msg;
  void Put(const void* p, size_t n) {
    if (n > 0) msg.append(static_cast<const char*>(p), n);
  }
  template <typename T>
  void Array(const std::vector<T>& v) {
    uint64_t n = v.size();
    Put(&n, 8);
    Put(v.data(), n * sizeof(T));
  }
  void Text(const std::string& t) { Array(std::vector<char>(t.begin(), t.end())); }
};

struct Reader {
  const std::string& msg;
  size_t pos = 1;
  template <typename T>
  bool Array(std::vector<T>& v) {
    uint64_t n = 0;
    if (msg.size() - pos < 8) return false;
    std::memcpy(&n, msg.data() + pos, 8);
    pos += 8;
    if (n > (msg.size() - pos) / sizeof(T)) return false;
    v.resize(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), msg.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
    return true;
  }
  bool Text(std::string& t) {
    std::vector<char> chars;
    if (!Array(chars)) return false;
    t.assign(chars.begin(), chars.end());
    return true;
  }
};

std::string EncodeResult(bool ok, const IndexedMesh& m, const std::string& error) {
  Writer w;
  uint8_t flag = ok ? 1 : 0;
  w.Put(&flag, 1);
  if (!ok) {
    w.Put(error.data(), error.size());
    return w.msg;
  }
  w.Array(m.positions);
  w.Array(m.face_first);
  w.Array(m.face_indices);
  w.Array(m.face_part);
  std::string names;
  for (const std::string& n : m.part_names) names += n + '\n';
  std::vector<char> chars(names.begin(), names.end());
  w.Array(chars);
  w.Array(m.face_material);
  w.Array(m.corner_uv);
  uint64_t materials = m.materials.size();
  w.Put(&materials, 8);
  for (const MeshMaterial& mat : m.materials) {
    w.Text(mat.name);
    w.Put(mat.color.data(), sizeof(mat.color));
    w.Text(mat.texture);
    w.Text(mat.texture_data ? *mat.texture_data : std::string());
  }
  return w.msg;
}

// The materials at the end of an answer; false when they are cut short.
bool DecodeMaterials(Reader& r, IndexedMesh& out) {
  uint64_t n = 0;
  if (r.msg.size() - r.pos < 8) return false;
  std::memcpy(&n, r.msg.data() + r.pos, 8);
  r.pos += 8;
  if (n > r.msg.size()) return false;
  for (uint64_t i = 0; i < n; ++i) {
    MeshMaterial m;
    std::string data;
    if (!r.Text(m.name) || r.msg.size() - r.pos < sizeof(m.color)) return false;
    std::memcpy(m.color.data(), r.msg.data() + r.pos, sizeof(m.color));
    r.pos += sizeof(m.color);
    if (!r.Text(m.texture) || !r.Text(data)) return false;
    if (!data.empty()) m.texture_data = std::make_shared<const std::string>(std::move(data));
    out.materials.push_back(std::move(m));
  }
  return true;
}

bool DecodeResult(const std::string& msg, IndexedMesh& out, std::string& error) {
  if (msg.empty()) {
    error = "the mesh reader stopped without an answer";
    return false;
  }
  if (msg[0] == 0) {
    error = msg.substr(1);
    return false;
  }
  Reader r{msg};
  std::vector<char> chars;
  if (!r.Array(out.positions) || !r.Array(out.face_first) || !r.Array(out.face_indices) || !r.Array(out.face_part) ||
      !r.Array(chars) || !r.Array(out.face_material) || !r.Array(out.corner_uv) || !DecodeMaterials(r, out) ||
      r.pos != msg.size()) {
    error = "the mesh reader's answer was cut short";
    return false;
  }
  std::string names(chars.begin(), chars.end());
  for (size_t p = 0; p < names.size();) {
    size_t e = names.find('\n', p);
    if (e == std::string::npos) break;
    out.part_names.push_back(names.substr(p, e - p));
    p = e + 1;
  }
  // The child is trusted to be consistent, but check: a bad index here would be a crash later.
  for (size_t f = 0; f < out.face_first.size(); ++f) {
    uint32_t end = f + 1 < out.face_first.size() ? out.face_first[f + 1] : static_cast<uint32_t>(out.face_indices.size());
    if (out.face_first[f] > end || end > out.face_indices.size() || out.face_part[f] >= out.part_names.size() ||
        out.face_part.size() != out.face_first.size() || out.face_material.size() != out.face_first.size() ||
        (out.face_material[f] >= out.materials.size() && out.face_material[f] != IndexedMesh::kNoMaterial) ||
        (!out.corner_uv.empty() && out.corner_uv.size() != 2 * out.face_indices.size())) {
      error = "the mesh reader's answer is inconsistent";
      return false;
    }
  }
  for (uint32_t i : out.face_indices) {
    if (i >= out.positions.size()) {
      error = "the mesh reader's answer is inconsistent";
      return false;
    }
  }
  return true;
}

}  // namespace

uint32_t IndexedMesh::FaceSize(size_t f) const {
  uint32_t end = f + 1 < face_first.size() ? face_first[f + 1] : static_cast<uint32_t>(face_indices.size());
  return end - face_first[f];
}

namespace {

// The reader process is this same executable started again (posix_spawn of
// /proc/self/exe) with SPLITGRAM_MESH_READER set: the static initializer
// below serves the request on stdin/stdout and exits before main() runs. A
// fresh process, not a fork: forking a process whose other threads may hold
// allocator locks can deadlock the child (ASan found it), and an exec'd
// reader that hangs, crashes or exhausts memory is still only an error here.
//
// Request: max_vertices, then one path per line. Answer: for each path, an
// 8-byte length and the encoded result.
std::string ReadEncoded(const std::string& path, const MeshLimits& limits);

std::string ServeRequest(const std::string& request) {
  MeshLimits limits;
  size_t nl = request.find('\n');
  limits.max_vertices = std::strtoull(request.substr(0, nl).c_str(), nullptr, 10);
  std::string all;
  for (size_t p = nl == std::string::npos ? request.size() : nl + 1; p < request.size();) {
    size_t e = request.find('\n', p);
    if (e == std::string::npos) e = request.size();
    std::string one = ReadEncoded(request.substr(p, e - p), limits);
    uint64_t n = one.size();
    all.append(reinterpret_cast<const char*>(&n), 8);
    all += one;
    p = e + 1;
  }
  return all;
}

struct ReaderEntry {
  ReaderEntry() {
    if (std::getenv("SPLITGRAM_MESH_READER") == nullptr) return;
    std::string request;
    char buf[1 << 16];
    for (;;) {
      ssize_t n = ::read(0, buf, sizeof(buf));
      if (n <= 0) break;
      request.append(buf, static_cast<size_t>(n));
    }
    std::string out = ServeRequest(request);
    for (size_t off = 0; off < out.size();) {
      ssize_t n = ::write(1, out.data() + off, out.size() - off);
      if (n <= 0) break;
      off += static_cast<size_t>(n);
    }
    ::_exit(0);
  }
};
const ReaderEntry kReaderEntry;

// Runs the reader on `request` and collects its answer within `seconds`.
bool RunReader(const std::string& request, double seconds, std::string& msg, std::string& error) {
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0) {
    error = "cannot start the mesh reader (pipe)";
    return false;
  }
  if (::pipe2(out, O_CLOEXEC) != 0) {
    ::close(in[0]);
    ::close(in[1]);
    error = "cannot start the mesh reader (pipe)";
    return false;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in[0], 0);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  std::vector<std::string> env_store;
  for (char** e = environ; *e != nullptr; ++e) env_store.push_back(*e);
  env_store.push_back("SPLITGRAM_MESH_READER=1");
  std::vector<char*> envp;
  for (std::string& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  char exe[] = "/proc/self/exe";
  char* argv[] = {exe, nullptr};
  pid_t pid = -1;
  int rc = ::posix_spawn(&pid, exe, &actions, nullptr, argv, envp.data());
  posix_spawn_file_actions_destroy(&actions);
  ::close(in[0]);
  ::close(out[1]);
  if (rc != 0) {
    ::close(in[1]);
    ::close(out[0]);
    error = fmt::format("cannot start the mesh reader ({})", std::strerror(rc));
    return false;
  }
  // The request is small (paths); the reader reads all of it before answering.
  for (size_t off = 0; off < request.size();) {
    ssize_t n = ::write(in[1], request.data() + off, request.size() - off);
    if (n <= 0) break;
    off += static_cast<size_t>(n);
  }
  ::close(in[1]);
  msg.clear();
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  bool timed_out = false;
  char buf[1 << 16];
  for (;;) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd pfd{out[0], POLLIN, 0};
    int r = ::poll(&pfd, 1, static_cast<int>(std::min<int64_t>(left.count(), 1000)));
    if (r < 0 && errno != EINTR) break;
    if (r <= 0) continue;
    ssize_t n = ::read(out[0], buf, sizeof(buf));
    if (n <= 0) break;
    msg.append(buf, static_cast<size_t>(n));
  }
  ::close(out[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    error = fmt::format("reading it took longer than {} s (raise it with `--max-mesh-seconds`)", seconds);
    return false;
  }
  if (WIFSIGNALED(status)) {
    error = fmt::format("the mesh reader crashed on it (signal {})", WTERMSIG(status));
    return false;
  }
  return true;
}

std::string Request(const std::vector<std::string>& paths, const MeshLimits& limits) {
  std::string r = std::to_string(limits.max_vertices) + "\n";
  for (const std::string& p : paths) r += p + "\n";
  return r;
}

// Checks done before a file goes to the reader.
bool Admissible(const std::string& path, const MeshLimits& limits, std::string& error) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    error = std::filesystem::exists(path, ec) ? "it is not a regular file" : "no such file";
    return false;
  }
  uint64_t bytes = std::filesystem::file_size(path, ec);
  if (bytes > limits.max_bytes) {
    error = fmt::format("it is {} bytes, more than the limit of {} (raise it with `--max-mesh-bytes`)", bytes,
                        limits.max_bytes);
    return false;
  }
  if (bytes == 0) {
    error = "the file is empty";
    return false;
  }
  return true;
}

std::string ReadEncoded(const std::string& path, const MeshLimits& limits) {
  IndexedMesh m;
  std::string why;
  bool ok = ReadWithAssimp(path, m, why, limits);
  return EncodeResult(ok, m, why);
}

}  // namespace

namespace {

// Reads the files `which` (indices into paths) in one reader process and
// decodes its answers; true for each file answered (read or refused by the
// reader). When the reader itself fails (hangs, crashes), nothing is
// answered and `reader_error` says why.
void ReadBatch(const std::vector<std::string>& paths, const std::vector<size_t>& which, const MeshLimits& limits,
               std::vector<IndexedMesh>& out, std::vector<std::string>& errors, std::vector<bool>& ok,
               std::vector<bool>& answered, std::string& reader_error) {
  std::vector<std::string> batch;
  for (size_t i : which) batch.push_back(paths[i]);
  std::string msg;
  if (!RunReader(Request(batch, limits), limits.max_seconds, msg, reader_error)) return;
  size_t pos = 0;
  for (size_t i : which) {
    uint64_t n = 0;
    if (msg.size() - pos < 8) break;
    std::memcpy(&n, msg.data() + pos, 8);
    pos += 8;
    if (n > msg.size() - pos) break;
    ok[i] = DecodeResult(msg.substr(pos, n), out[i], errors[i]);
    answered[i] = true;
    pos += n;
  }
  if (msg.empty()) {
    reader_error = "the mesh reader stopped without an answer";
  } else if (pos != msg.size() ||
             std::any_of(which.begin(), which.end(), [&](size_t i) { return !answered[i]; })) {
    reader_error = "the mesh reader's answer was cut short";
  }
}

// Faces with the file's materials (Face::material is the file's material
// index + 1, up to 65535 materials) and texture coordinates where a textured
// material needs them.
geo::Geometry ToGeometry(const IndexedMesh& m) {
  geo::Geometry g;
  std::vector<geo::Vec3> pts;
  const bool keep_materials = m.materials.size() < 65535 && m.face_material.size() == m.face_first.size();
  for (size_t f = 0; f < m.face_first.size(); ++f) {
    pts.clear();
    uint32_t n = m.FaceSize(f);
    for (uint32_t i = 0; i < n; ++i) pts.push_back(m.positions[m.face_indices[m.face_first[f] + i]]);
    const uint16_t material =
        keep_materials && m.face_material[f] != IndexedMesh::kNoMaterial ? static_cast<uint16_t>(m.face_material[f] + 1) : 0;
    const bool textured = material > 0 && m.materials[m.face_material[f]].textured() && !m.corner_uv.empty();
    g.AddFace(pts.data(), textured ? m.corner_uv.data() + 2 * m.face_first[f] : nullptr, n, geo::FaceTag::None,
              material);
  }
  return g;
}

}  // namespace

bool LoadIndexedMesh(const std::string& path, IndexedMesh& out, std::string& error, const MeshLimits& limits) {
  std::vector<IndexedMesh> meshes;
  std::vector<std::string> errors;
  bool ok = LoadIndexedMeshes({path}, meshes, errors, limits)[0];
  out = std::move(meshes[0]);
  error = errors[0];
  return ok;
}

std::vector<bool> LoadIndexedMeshes(const std::vector<std::string>& paths, std::vector<IndexedMesh>& out,
                                    std::vector<std::string>& errors, const MeshLimits& limits) {
  out.assign(paths.size(), IndexedMesh());
  errors.assign(paths.size(), "");
  std::vector<bool> answered(paths.size(), false), ok(paths.size(), false);
  std::vector<size_t> readable;
  for (size_t i = 0; i < paths.size(); ++i) {
    if (paths[i].find('\n') != std::string::npos) {
      errors[i] = "the path has a line break in it";
    } else if (Admissible(paths[i], limits, errors[i])) {
      if (city::LooksLikeCityJson(paths[i])) {
        // CityJSON is read here, by our own parser (no assimp to isolate).
        city::City c;
        ok[i] = city::ReadCityJson(paths[i], c, errors[i], {limits.max_bytes, limits.max_vertices});
        if (ok[i]) city::ToIndexedMesh(c, out[i]);
        if (ok[i] && out[i].face_first.empty()) {
          ok[i] = false;
          errors[i] = fmt::format("{}: no CityObject has surfaces", paths[i]);
        }
        answered[i] = true;
        continue;
      }
      readable.push_back(i);
    }
    if (!errors[i].empty()) answered[i] = true;
  }
  if (readable.empty()) return ok;
  // One reader for all of them.
  std::string reader_error;
  ReadBatch(paths, readable, limits, out, errors, ok, answered, reader_error);
  // What it did not answer (a reader that hung or crashed on one of several
  // files) is read on its own, so that the error names the right file.
  for (size_t i : readable) {
    if (answered[i]) continue;
    if (readable.size() == 1) {
      errors[i] = reader_error;
      continue;
    }
    std::string why;
    ReadBatch(paths, {i}, limits, out, errors, ok, answered, why);
    if (!answered[i]) errors[i] = why;
  }
  return ok;
}

bool LoadMeshFile(const std::string& path, geo::Geometry& out, std::string& error, const MeshLimits& limits) {
  IndexedMesh m;
  if (!LoadIndexedMesh(path, m, error, limits)) return false;
  out = ToGeometry(m);
  return true;
}

namespace {
std::shared_ptr<Asset> MakeAsset(const IndexedMesh& m) {
  auto asset = std::make_shared<Asset>();
  asset->geometry = ToGeometry(m);
  asset->materials = std::make_shared<const std::vector<MeshMaterial>>(m.materials);
  geo::Bounds b = geo::BoundsOf(asset->geometry);
  geo::Translate(asset->geometry, -b.min);
  asset->size = b.max - b.min;
  return asset;
}
}  // namespace

void AssetCache::Preload(const std::vector<std::string>& paths) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> unread;
  for (const std::string& p : paths) {
    if (!entries_.count(p) && std::find(unread.begin(), unread.end(), p) == unread.end()) unread.push_back(p);
  }
  if (unread.empty()) return;
  std::vector<IndexedMesh> meshes;
  std::vector<std::string> errors;
  std::vector<bool> ok = LoadIndexedMeshes(unread, meshes, errors, limits_);
  for (size_t i = 0; i < unread.size(); ++i) {
    Entry e;
    if (ok[i]) {
      e.asset = MakeAsset(meshes[i]);
    } else {
      e.error = errors[i];
    }
    entries_.emplace(unread[i], std::move(e));
  }
}

std::shared_ptr<const Asset> AssetCache::Get(const std::string& path, std::string& error) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = entries_.find(path);
  if (it == entries_.end()) {
    Entry e;
    IndexedMesh m;
    if (LoadIndexedMesh(path, m, e.error, limits_)) e.asset = MakeAsset(m);
    it = entries_.emplace(path, std::move(e)).first;
  }
  error = it->second.error;
  return it->second.asset;
}

}  // namespace sg

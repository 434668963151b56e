// OBJ + MTL. The vertex, normal, texture-coordinate and face lines are cut
// into jobs of kLinesPerJob lines; a window of jobs is formatted in parallel
// (text_format.h) while the one before it is written, in order, so the file
// is the same for any number of threads and memory stays at two windows of
// text.

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>

#include "runtime/export/export_internal.h"
#include "runtime/export/text_format.h"
#include "runtime/interp/work_pool.h"
#include "runtime/mesh/texture.h"

namespace sg::export_detail {

namespace fs = std::filesystem;

namespace {

constexpr size_t kLinesPerJob = size_t{1} << 16;
// The longest line each kind of job writes: "vn " and three floats, or "f "
// and three v/vt/vn triples of ten-digit numbers.
constexpr size_t kMaxVertexLine = 4 + 3 * (text::kMaxNumberChars + 1);
constexpr size_t kMaxFaceLine = 2 + 3 * (3 * 10 + 3);
// Room past the end for fixed-size copies of a number's text.
constexpr size_t kSlack = 32;

enum class JobKind { Text, Positions, Normals, Uvs, Faces };

// Lines [begin, end) of one kind (faces: positions of GroupOrder::order),
// or literal text.
struct Job {
  JobKind kind = JobKind::Text;
  size_t begin = 0, end = 0;
  std::string text;
};

// Neighbouring vertices share most coordinates (a face's corners, its
// normal), so each component keeps the text of its last value.
struct LastNumber {
  bool set = false;
  uint32_t bits = 0;
  size_t size = 0;
  char text[text::kMaxNumberChars];
};

char* FormatVectors(const float* values, size_t begin, size_t end, const char* tag, size_t tag_size, int size,
                    char* p) {
  LastNumber last[3];
  for (size_t i = begin; i < end; ++i) {
    std::memcpy(p, tag, tag_size);
    p += tag_size;
    const float* v = values + static_cast<size_t>(size) * i;
    for (int k = 0; k < size; ++k) {
      uint32_t bits;
      std::memcpy(&bits, &v[k], sizeof bits);
      LastNumber& l = last[k];
      if (l.set && bits == l.bits) {
        // Whole-array copy: the buffer has kSlack bytes to spare at its end.
        std::memcpy(p, l.text, sizeof l.text);
      } else {
        char* e = text::AppendFloat(p, v[k]);
        l.set = true;
        l.bits = bits;
        l.size = static_cast<size_t>(e - p);
        // Fixed-size copies compile to a few moves; the bytes past the number
        // are never read back.
        std::memcpy(l.text, p, sizeof l.text);
      }
      p += l.size;
      *p++ = k + 1 < size ? ' ' : '\n';
    }
  }
  return p;
}

// "f a//a b//b c//c" (without texture coordinates) or "f a/a/a ...". Each
// number is copied as a fixed 16 bytes (the buffer has room past its end);
// only its own digits count.
char* FormatFaces(const Mesh& mesh, const GroupOrder& g, size_t begin, size_t end, bool uvs, char* p) {
  char number[16];
  for (size_t k = begin; k < end; ++k) {
    const uint32_t* t = &mesh.indices[3 * static_cast<size_t>(g.order[k])];
    *p++ = 'f';
    for (int j = 0; j < 3; ++j) {
      *p++ = ' ';
      const size_t n = static_cast<size_t>(text::AppendU32(number, t[j] + 1) - number);
      std::memcpy(p, number, sizeof number);
      p += n;
      *p++ = '/';
      if (uvs) {
        std::memcpy(p, number, sizeof number);
        p += n;
      }
      *p++ = '/';
      std::memcpy(p, number, sizeof number);
      p += n;
    }
    *p++ = '\n';
  }
  return p;
}

// The jobs after the header, in file order.
std::vector<Job> ObjJobs(const Mesh& mesh, const GroupOrder& g, bool uvs, bool instance_nodes) {
  std::vector<Job> jobs;
  auto add_lines = [&jobs](JobKind kind, size_t begin, size_t end) {
    for (size_t b = begin; b < end; b += kLinesPerJob) jobs.push_back({kind, b, std::min(end, b + kLinesPerJob), {}});
  };
  add_lines(JobKind::Positions, 0, mesh.vertex_count());
  add_lines(JobKind::Normals, 0, mesh.normals.size() / 3);
  if (uvs) add_lines(JobKind::Uvs, 0, mesh.uvs.size() / 2);
  for (size_t gi = 0; gi < mesh.groups.size(); ++gi) {
    const MeshGroup& grp = mesh.groups[gi];
    const MeshSymbol& sym = mesh.symbols[grp.symbol];
    jobs.push_back({JobKind::Text, 0, 0,
                    fmt::format("# terminal {} from rule {} line {}\ng {}\nusemtl {}\n", sym.name, sym.rule, sym.line,
                                GroupName(mesh, grp), MaterialName(mesh, grp.material))});
    std::vector<NodeRun> runs = InstanceRuns(mesh, g, gi, instance_nodes);
    for (size_t r = 0; r < runs.size(); ++r) {
      if (instance_nodes) jobs.push_back({JobKind::Text, 0, 0, fmt::format("o {}_{}\n", GroupName(mesh, grp), r)});
      add_lines(JobKind::Faces, runs[r].k0, runs[r].k1);
    }
  }
  return jobs;
}

// A job's text; its storage is kept from job to job and never cleared.
struct TextBuffer {
  std::unique_ptr<char[]> data;
  size_t capacity = 0, size = 0;
  char* Reserve(size_t n) {
    n += kSlack;
    if (n > capacity) {
      data.reset(new char[n]);
      capacity = n;
    }
    return data.get();
  }
};

void FormatJob(const Mesh& mesh, const GroupOrder& g, bool uvs, const Job& job, TextBuffer& out) {
  const size_t lines = job.end - job.begin;
  char* begin = nullptr;
  char* p = nullptr;
  switch (job.kind) {
    case JobKind::Text:
      begin = out.Reserve(job.text.size());
      p = std::copy(job.text.begin(), job.text.end(), begin);
      break;
    case JobKind::Positions:
      p = FormatVectors(mesh.positions.data(), job.begin, job.end, "v ", 2, 3,
                        begin = out.Reserve(lines * kMaxVertexLine));
      break;
    case JobKind::Normals:
      p = FormatVectors(mesh.normals.data(), job.begin, job.end, "vn ", 3, 3,
                        begin = out.Reserve(lines * kMaxVertexLine));
      break;
    case JobKind::Uvs:
      p = FormatVectors(mesh.uvs.data(), job.begin, job.end, "vt ", 3, 2, begin = out.Reserve(lines * kMaxVertexLine));
      break;
    case JobKind::Faces:
      p = FormatFaces(mesh, g, job.begin, job.end, uvs, begin = out.Reserve(lines * kMaxFaceLine));
      break;
  }
  out.size = static_cast<size_t>(p - begin);
}

// The MTL file: one material per mesh material, textures referred to where
// they are (relative to the OBJ's folder) or, embedded, written beside it.
void WriteMtl(const Mesh& mesh, const fs::path& p, bool uvs, AtomicFile& mtl,
              std::vector<std::unique_ptr<AtomicFile>>& images) {
  TextSink out(mtl);
  out.Print("# splitgram materials\n");
  for (uint32_t i = 0; i < mesh.materials.size(); ++i) {
    const MeshMaterial& m = mesh.materials[i];
    const auto& c = m.color;
    out.Print("newmtl {}\nKd {} {} {}\nKa 0 0 0\nd 1\n", MaterialName(mesh, i), c[0], c[1], c[2]);
    if (uvs && m.texture_data && !m.texture_data->empty()) {
      const char* mime = GltfMimeType(*m.texture_data);
      std::string name = fmt::format("{}_texture{}.{}", p.stem().string(), i,
                                     mime != nullptr && std::strcmp(mime, "image/jpeg") == 0 ? "jpg" : "png");
      images.push_back(std::make_unique<AtomicFile>((p.parent_path() / name).string()));
      images.back()->Write(*m.texture_data);
      out.Print("map_Kd {}\n", name);
    } else if (uvs && !m.texture.empty()) {
      std::error_code ec;
      fs::path rel = fs::relative(m.texture, fs::absolute(p.parent_path(), ec), ec);
      out.Print("map_Kd {}\n", ec || rel.empty() ? m.texture : rel.generic_string());
    }
    out.Print("\n");
  }
}

}  // namespace

bool WriteObj(const Mesh& mesh, const std::string& path, bool instance_nodes, int threads, std::string& error) {
  instance_nodes = instance_nodes && InstancesRecorded(mesh);
  fs::path p(path);
  std::string mtl_name = p.stem().string() + ".mtl";
  AtomicFile mtl((p.parent_path() / mtl_name).string());
  std::vector<std::unique_ptr<AtomicFile>> images;
  const bool uvs = !mesh.uvs.empty() && mesh.uvs.size() == 2 * mesh.vertex_count();
  WriteMtl(mesh, p, uvs, mtl, images);

  AtomicFile obj(path);
  obj.Write(fmt::format("# splitgram: {} vertices, {} triangles\nmtllib {}\n", mesh.vertex_count(),
                        mesh.triangle_count(), mtl_name));
  const GroupOrder g = SortByGroup(mesh);
  const std::vector<Job> jobs = ObjJobs(mesh, g, uvs, instance_nodes);
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Windows of a few jobs per thread: enough to balance, little memory. The
  // next window is formatted while this one is written.
  const size_t window = 4 * static_cast<size_t>(threads);
  std::vector<TextBuffer> text(2 * window);
  WorkPool pool(threads);
  auto schedule = [&](size_t first) {
    for (size_t j = first; j < std::min(jobs.size(), first + window); ++j) {
      TextBuffer* out = &text[j % (2 * window)];
      pool.Run([&mesh, &g, uvs, job = &jobs[j], out](int) { FormatJob(mesh, g, uvs, *job, *out); });
    }
  };
  schedule(0);
  pool.Wait();
  for (size_t first = 0; first < jobs.size() && obj.ok(); first += window) {
    schedule(first + window);
    for (size_t j = first; j < std::min(jobs.size(), first + window); ++j) {
      const TextBuffer& t = text[j % (2 * window)];
      obj.Write(t.data.get(), t.size);
    }
    pool.Wait();
  }
  for (auto& image : images) {
    if (!image->Commit(error)) return false;
  }
  return mtl.Commit(error) && obj.Commit(error);
}

}  // namespace sg::export_detail

// Output and one-to-many benchmark of issue #19, figures measured in one run:
//
//   grid   the facade grid at floors = tiles = 300 (5.76 M triangles, 11.5 M
//          vertices) derived on all threads, then written as OBJ on one
//          thread and on all, as GLB, and as OBJ the way the writer did before
//          (one fmt call per line into a 1 MB buffer), for the ratio; OBJ
//          throughput in GB/s of text, per core too. End to end is the median
//          derive plus the median OBJ write on all threads.
//   split  `Lot --> split(x) { 0.00001 : A. }*` on a 10 x 10 lot: 1 M parts of
//          one shape, on one thread and on all.
//
//   output_bench [--runs N] [--out DIR]   (DIR defaults to /dev/shm, in memory,
//                                          so the disk does not set the pace)
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "bench/facade_grid.h"
#include "compiler/check/check.h"
#include "runtime/export/export.h"
#include "runtime/interp/derive.h"

namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// CPU seconds of this process so far (user, system).
std::pair<double, double> CpuSeconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return {ru.ru_utime.tv_sec + ru.ru_utime.tv_usec / 1e6, ru.ru_stime.tv_sec + ru.ru_stime.tv_usec / 1e6};
}

std::unique_ptr<sg::ir::Program> Compile(const std::string& text) {
  sg::DiagnosticEngine diags;
  sg::Compilation c = sg::CompileText("bench.sg", text, diags);
  if (diags.has_errors()) return nullptr;
  return std::move(c.program);
}

// The writer as it was: a fmt call per line into a 1 MB buffer (positions,
// normals and faces in the mesh's order; no groups, no materials).
bool WriteObjPerLine(const sg::Mesh& mesh, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  fmt::memory_buffer buf;
  auto flush = [&] {
    std::fwrite(buf.data(), 1, buf.size(), f);
    buf.clear();
  };
  auto out = std::back_inserter(buf);
  for (size_t i = 0; i < mesh.positions.size(); i += 3) {
    fmt::format_to(out, "v {} {} {}\n", mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2]);
    if (buf.size() > (1u << 20)) flush();
  }
  for (size_t i = 0; i < mesh.normals.size(); i += 3) {
    fmt::format_to(out, "vn {} {} {}\n", mesh.normals[i], mesh.normals[i + 1], mesh.normals[i + 2]);
    if (buf.size() > (1u << 20)) flush();
  }
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const uint32_t* v = &mesh.indices[3 * t];
    fmt::format_to(out, "f {0}//{0} {1}//{1} {2}//{2}\n", v[0] + 1, v[1] + 1, v[2] + 1);
    if (buf.size() > (1u << 20)) flush();
  }
  flush();
  return std::fclose(f) == 0;
}

int Grid(int runs, const std::string& dir, int cores) {
  auto program = Compile(sg::kFacadeGridGrammar);
  if (!program) return 1;
  sg::StartShape lot;
  lot.footprint = {{0, 0, 0}, {900, 0, 0}, {900, 0, 900}, {0, 0, 900}};
  lot.attrs = {{"floors", sg::ir::Value::Float(300)}, {"tiles", sg::ir::Value::Float(300)}};
  const std::string obj = (std::filesystem::path(dir) / "output_bench.obj").string();
  const std::string glb = (std::filesystem::path(dir) / "output_bench.glb").string();
  std::vector<double> derive_s, obj1_s, objn_s, glb_s, per_line_s, user_s, system_s;
  uint64_t obj_bytes = 0;
  size_t triangles = 0;
  for (int r = 0; r < runs; ++r) {
    auto t0 = Clock::now();
    sg::DeriveResult result = sg::Derive(*program, {lot}, {});
    derive_s.push_back(Seconds(t0, Clock::now()));
    if (!result.ok()) return 1;
    triangles = result.mesh.triangle_count();
    std::string error;
    for (int threads : {1, cores}) {
      sg::ExportOptions options;
      options.threads = threads;
      auto w0 = Clock::now();
      auto c0 = CpuSeconds();
      if (!sg::WriteMesh(result.mesh, obj, sg::MeshFormat::Obj, error, options)) {
        fmt::print(stderr, "{}\n", error);
        return 1;
      }
      (threads == 1 ? obj1_s : objn_s).push_back(Seconds(w0, Clock::now()));
      if (threads == cores) {
        auto c1 = CpuSeconds();
        user_s.push_back(c1.first - c0.first);
        system_s.push_back(c1.second - c0.second);
      }
    }
    obj_bytes = std::filesystem::file_size(obj);
    auto g0 = Clock::now();
    if (!sg::WriteMesh(result.mesh, glb, sg::MeshFormat::Glb, error)) return 1;
    glb_s.push_back(Seconds(g0, Clock::now()));
    auto p0 = Clock::now();
    if (!WriteObjPerLine(result.mesh, obj)) return 1;
    per_line_s.push_back(Seconds(p0, Clock::now()));
  }
  std::filesystem::remove(obj);
  std::filesystem::remove(std::filesystem::path(obj).replace_extension(".mtl"));
  std::filesystem::remove(glb);
  const double gb = obj_bytes / 1e9;
  fmt::print("grid: {} triangles, OBJ {:.0f} MB, {} runs, medians\n", triangles, obj_bytes / 1e6, runs);
  fmt::print("  derive (all threads)          {:7.3f} s\n", Median(derive_s));
  fmt::print("  OBJ, 1 thread                 {:7.3f} s  {:5.2f} GB/s\n", Median(obj1_s), gb / Median(obj1_s));
  fmt::print("  OBJ, {} threads                {:7.3f} s  {:5.2f} GB/s, {:4.2f} GB/s per core\n", cores,
             Median(objn_s), gb / Median(objn_s), gb / Median(objn_s) / cores);
  fmt::print("  OBJ, {} threads, CPU time       {:7.3f} s user + {:.3f} s system: {:4.2f} GB per CPU second, {:4.2f} "
             "formatting (user)\n",
             cores, Median(user_s), Median(system_s), gb / (Median(user_s) + Median(system_s)), gb / Median(user_s));
  fmt::print("  OBJ, a fmt call per line      {:7.3f} s  {:5.2f} GB/s  (writer / this: {:.1f}x faster)\n",
             Median(per_line_s), gb / Median(per_line_s), Median(per_line_s) / Median(objn_s));
  fmt::print("  GLB                           {:7.3f} s\n", Median(glb_s));
  fmt::print("  derive + OBJ end to end       {:7.3f} s  (target: under 3 s)\n", Median(derive_s) + Median(objn_s));
  fmt::print("  derive + GLB end to end       {:7.3f} s\n", Median(derive_s) + Median(glb_s));
  return 0;
}

int Split(int runs, int cores) {
  auto program = Compile("Lot --> split(x) { 0.00001 : A. }*\n");
  if (!program) return 1;
  sg::StartShape lot;
  lot.box = {10, 0, 10};
  fmt::print("split: one shape into parts, {} runs, medians\n", runs);
  for (int threads : {1, cores}) {
    std::vector<double> s;
    size_t parts = 0;
    for (int r = 0; r < runs; ++r) {
      sg::DeriveOptions options;
      options.threads = threads;
      auto t0 = Clock::now();
      sg::DeriveResult result = sg::Derive(*program, {lot}, options);
      s.push_back(Seconds(t0, Clock::now()));
      if (!result.ok()) {
        fmt::print(stderr, "{}\n", result.diagnostics[0].message);
        return 1;
      }
      parts = result.mesh.symbol_instances.empty() ? 0 : result.mesh.symbol_instances.back();
    }
    fmt::print("  {} thread{}: {} parts in {:.3f} s, {:.2f} M parts/s  (target: under 1 s)\n", threads,
               threads == 1 ? " " : "s", parts, Median(s), parts / Median(s) / 1e6);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  std::string dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--out" && i + 1 < argc) {
      dir = argv[++i];
    } else {
      fmt::print(stderr, "usage: output_bench [--runs N] [--out DIR]\n");
      return 2;
    }
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  fmt::print("splitgram output benchmark: {} hardware threads, files in {}\n", cores, dir);
  return Grid(runs, dir, cores) != 0 || Split(runs, cores) != 0 ? 1 : 0;
}

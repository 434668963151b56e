// Helpers that let tests speak the domain: compile text, derive it, check the
// mesh it gives.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <string>
#include <vector>

#include "compiler/check/check.h"
#include "runtime/interp/derive.h"

namespace sg::test {

struct Derived {
  DiagnosticEngine diags;
  Compilation compilation;
  DeriveResult result;
  MeshSummary summary;
};

// Compiles and derives `text` on the given start shapes (a 10 x 10 lot when
// empty); fails the test on compile errors.
inline Derived DeriveText(const std::string& text, std::vector<StartShape> starts = {}, DeriveOptions options = {}) {
  Derived d;
  d.compilation = CompileText("test.sg", text, d.diags);
  EXPECT_FALSE(d.diags.has_errors()) << (d.diags.diagnostics().empty() ? "" : d.diags.diagnostics()[0].message);
  if (d.diags.has_errors()) return d;
  if (starts.empty()) {
    StartShape s;
    s.footprint = {{0, 0, 0}, {10, 0, 0}, {10, 0, 10}, {0, 0, 10}};
    starts.push_back(s);
  }
  d.result = Derive(*d.compilation.program, starts, options);
  d.summary = Summarize(d.result.mesh);
  return d;
}

inline StartShape Box(double w, double h, double depth) {
  StartShape s;
  s.box = {w, h, depth};
  return s;
}

inline StartShape Lot(std::vector<std::pair<double, double>> xz) {
  StartShape s;
  for (auto [x, z] : xz) s.footprint.push_back({x, 0, z});
  return s;
}

inline uint64_t Terminals(const MeshSummary& s, const std::string& name) {
  for (const auto& [n, c] : s.per_symbol) {
    if (n == name) return c;
  }
  return 0;
}

struct MeshExpectation {
  size_t triangles;
  std::array<double, 3> min;
  std::array<double, 3> max;
};

inline void ExpectMesh(const MeshSummary& s, const MeshExpectation& e, double tol = 1e-4) {
  EXPECT_EQ(s.triangles, e.triangles);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.min[k], e.min[k], tol) << "min[" << k << "]";
    EXPECT_NEAR(s.max[k], e.max[k], tol) << "max[" << k << "]";
  }
}

// A fresh folder for the running test: TempDir()/area/TestName.
inline std::filesystem::path FreshTestDir(const std::string& area) {
  std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / area /
                              testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The splitgram binary run with `args` (a shell command line), its exit code
// and what it printed; stdout and stderr go through files in `dir`.
struct Ran {
  int code = -1;
  std::string out, err;
};

inline Ran RunSplitgram(const std::string& args, const std::filesystem::path& dir) {
  Ran r;
  std::filesystem::path out = dir / "stdout", err = dir / "stderr";
  int status = std::system((std::string(SG_BINARY) + " " + args + " > " + out.string() + " 2> " + err.string()).c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

}  // namespace sg::test

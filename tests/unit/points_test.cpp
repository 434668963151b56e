// Point clouds: the readers (PLY in three encodings, XYZ, PTS, PCD), the
// writer, their errors, and the segmentation score.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "extractor/points/cloud_segment.h"
#include "extractor/points/complete.h"
#include "runtime/points/point_cloud.h"
#include "runtime/points/point_index.h"

namespace sg::points {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("sg_points_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

template <typename T>
std::string Raw(T v, bool big = false) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  if (big) std::reverse(s.begin(), s.end());
  return s;
}

TEST(PointsRead, AsciiPlyWithNormalsColoursAttributesAndFaces) {
  std::string text =
      "ply\nformat ascii 1.0\ncomment a comment\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nproperty int segment_index\nelement face 0\nproperty list uchar int vertex_indices\n"
      "end_header\n0 0 0 0 0 2 255 0 0 4\n1 0 0 0 0 1 0 255 0 4\n0 1.5 0 0 3 0 0 0 255 -1\n";
  PointCloud c;
  std::string error;
  ASSERT_TRUE(ReadPointCloudBytes(text, "a.ply", c, error)) << error;
  ASSERT_EQ(c.size(), 3u);
  EXPECT_FLOAT_EQ(c.xyz[2][1], 1.5f);
  ASSERT_TRUE(c.has_normals());
  EXPECT_FLOAT_EQ(c.normal[0][2], 1.0f);  // normalised
  EXPECT_FLOAT_EQ(c.normal[2][1], 1.0f);
  ASSERT_EQ(c.color.size(), 3u);
  EXPECT_EQ(c.color[1][1], 255);
  const PointCloud::Attribute* seg = c.Find("segment_index");
  ASSERT_NE(seg, nullptr);
  EXPECT_EQ(seg->values, (std::vector<double>{4, 4, -1}));
}

TEST(PointsRead, BinaryPlyBothByteOrdersSkippingAnElementBefore) {
  for (bool big : {false, true}) {
    std::string h = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement camera 1\nproperty list uchar float k\nelement vertex 2\nproperty double x\n"
                    "property double y\nproperty double z\nproperty ushort intensity\nend_header\n";
    std::string b = Raw<uint8_t>(2) + Raw(1.0f, big) + Raw(2.0f, big);  // the camera: a list of two floats
    for (int i = 0; i < 2; ++i) b += Raw(double(i), big) + Raw(double(10 + i), big) + Raw(-0.5, big) + Raw<uint16_t>(uint16_t(700 + i), big);
    PointCloud c;
    std::string error;
    ASSERT_TRUE(ReadPointCloudBytes(h + b, "b.ply", c, error)) << error;
    ASSERT_EQ(c.size(), 2u);
    EXPECT_FLOAT_EQ(c.xyz[1][1], 11.0f);
    EXPECT_FLOAT_EQ(c.xyz[1][2], -0.5f);
    ASSERT_NE(c.Find("intensity"), nullptr);
    EXPECT_EQ(c.Find("intensity")->values[1], 701);
    EXPECT_FALSE(c.has_normals());
  }
}

TEST(PointsRead, PlyErrorsNameLineAndColumn) {
  PointCloud c;
  std::string error;
  EXPECT_FALSE(ReadPointCloudBytes("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty floot y\n", "h.ply",
                                   c, error));
  EXPECT_EQ(error, "h.ply:5:10: unknown PLY type `floot`");
  std::string head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_FALSE(ReadPointCloudBytes(head + "0 0 0\n1 zero 0\n", "n.ply", c, error));
  EXPECT_EQ(error, "n.ply:9:3: `zero` is not a number (property `y` of element `vertex`)");
  EXPECT_FALSE(ReadPointCloudBytes(head + "0 0 0\n1 1\n", "t.ply", c, error));
  EXPECT_NE(error.find("t.ply:10: the file ends inside element `vertex` 1 of 2"), std::string::npos) << error;
  EXPECT_FALSE(ReadPointCloudBytes(head + "0 0 0\n1 nan 1\n", "f.ply", c, error));
  EXPECT_NE(error.find("not a finite number"), std::string::npos) << error;
  // A count the bytes cannot hold is refused before anything is allocated.
  std::string huge = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
                     "property float z\nend_header\n";
  CloudLimits limits;
  limits.max_points = 5'000'000'000ull;
  EXPECT_FALSE(ReadPointCloudBytes(huge + "abc", "big.ply", c, error, limits));
  EXPECT_NE(error.find("big.ply:3:"), std::string::npos) << error;
  EXPECT_NE(error.find("only 3 bytes follow"), std::string::npos) << error;
  EXPECT_FALSE(ReadPointCloudBytes(huge, "limit.ply", c, error));
  EXPECT_NE(error.find("over the limit"), std::string::npos) << error;
  EXPECT_EQ(c.size(), 0u);
}

TEST(PointsRead, XyzTellsNormalsFromColours) {
  PointCloud n, k;
  std::string error;
  ASSERT_TRUE(ReadPointCloudBytes("# scan\n0 0 0 0 0 1\n1 0 0 0.6 0.8 0\n", "n.xyz", n, error)) << error;
  EXPECT_TRUE(n.has_normals());
  EXPECT_TRUE(n.color.empty());
  ASSERT_TRUE(ReadPointCloudBytes("0,0,0,255,0,10\n1,0,0,0,255,20\n", "k.xyz", k, error)) << error;
  EXPECT_FALSE(k.has_normals());
  ASSERT_EQ(k.color.size(), 2u);
  EXPECT_EQ(k.color[1][2], 20);
  EXPECT_FALSE(ReadPointCloudBytes("1 2\n0 0 0\n", "bad.xyz", k, error));
  EXPECT_EQ(error, "bad.xyz:1: a point needs at least 3 numbers (x y z), this line has 2");
  EXPECT_FALSE(ReadPointCloudBytes("0 0 0\n1 2 x3\n", "word.xyz", k, error));
  EXPECT_EQ(error, "word.xyz:2:5: `x3` is not a number");
  EXPECT_FALSE(ReadPointCloudBytes("0 0 0\n1 2 3 4\n", "mix.xyz", k, error));
  EXPECT_EQ(error, "mix.xyz:2: this line has 4 numbers where the lines before it have 3");
}

TEST(PointsRead, PtsWithCountIntensityAndColour) {
  PointCloud c;
  std::string error;
  ASSERT_TRUE(ReadPointCloudBytes("2\n0 0 0 -1200 10 20 30\n1 1 1 -800 40 50 60\n", "s.pts", c, error)) << error;
  ASSERT_EQ(c.size(), 2u);
  ASSERT_NE(c.Find("intensity"), nullptr);
  EXPECT_EQ(c.Find("intensity")->values[0], -1200);
  EXPECT_EQ(c.color[1][0], 40);
}

TEST(PointsRead, PcdAsciiAndBinaryThroughPcl) {
  std::string ascii = TempPath("a.pcd");
  WriteBytes(ascii,
             "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z intensity\nSIZE 4 4 4 4 4 4 4\n"
             "TYPE F F F F F F F\nCOUNT 1 1 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
             "0 0 0 0 0 1 5\n1 0 0 0 0 1 6\nnan nan nan 0 0 1 7\n");
  PointCloud c;
  std::string error;
  ASSERT_TRUE(ReadPointCloud(ascii, c, error)) << error;
  ASSERT_EQ(c.size(), 2u);  // the unmeasured (NaN) point is skipped
  EXPECT_TRUE(c.has_normals());
  ASSERT_NE(c.Find("intensity"), nullptr);
  EXPECT_EQ(c.Find("intensity")->values[1], 6);
  EXPECT_EQ(c.warnings.size(), 1u);

  std::string binary = TempPath("b.pcd");
  std::string body;
  for (int i = 0; i < 4; ++i) body += Raw(float(i)) + Raw(float(2 * i)) + Raw(float(3 * i));
  WriteBytes(binary, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary\n" + body);
  ASSERT_TRUE(ReadPointCloud(binary, c, error)) << error;
  ASSERT_EQ(c.size(), 4u);
  EXPECT_FLOAT_EQ(c.xyz[3][2], 9.0f);

  // A header claiming more points than the file holds is refused before PCL sizes a buffer for them.
  WriteBytes(binary, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10000000\nHEIGHT 1\n"
                     "POINTS 10000000\nDATA binary\n" + body);
  EXPECT_FALSE(ReadPointCloud(binary, c, error));
  EXPECT_NE(error.find("declares 10000000 points of 12 bytes"), std::string::npos) << error;
  EXPECT_FALSE(ReadPointCloud(TempPath("missing.pcd"), c, error));
  EXPECT_NE(error.find("no such file"), std::string::npos) << error;
}

TEST(PointsWrite, BinaryPlyReadsBackExactly) {
  PointCloud c;
  for (int i = 0; i < 50; ++i) {
    c.xyz.push_back({float(i) * 0.1f, float(i * i) * 0.01f, -float(i)});
    c.normal.push_back({0, 1, 0});
    c.color.push_back({uint8_t(i), uint8_t(2 * i), uint8_t(3 * i)});
  }
  auto& a = c.Add("label");
  for (int i = 0; i < 50; ++i) a.values[size_t(i)] = i % 7 - 1;
  std::string path = TempPath("w.ply"), error;
  ASSERT_TRUE(WritePointCloud(path, c, error)) << error;
  EXPECT_TRUE(IsPointCloudFile(path));
  PointCloud back;
  ASSERT_TRUE(ReadPointCloud(path, back, error)) << error;
  EXPECT_EQ(back.xyz, c.xyz);
  EXPECT_EQ(back.normal, c.normal);
  EXPECT_EQ(back.color, c.color);
  ASSERT_NE(back.Find("label"), nullptr);
  EXPECT_EQ(back.Find("label")->values, a.values);
}

TEST(PointsIndex, NearestAndSpacing) {
  std::vector<Point> grid;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) grid.push_back({float(i) * 0.5f, float(j) * 0.5f, 0});
  PointIndex index(grid);
  double d;
  long k = index.Nearest({2.1f, 3.9f, 0.3f}, d);
  ASSERT_GE(k, 0);
  EXPECT_FLOAT_EQ(grid[size_t(k)][0], 2.0f);
  EXPECT_FLOAT_EQ(grid[size_t(k)][1], 4.0f);
  EXPECT_NEAR(d, std::sqrt(0.01 + 0.01 + 0.09), 1e-6);
  EXPECT_NEAR(MedianSpacing(grid, index), 0.5, 1e-6);
}

TEST(PointsScore, AdjustedRandIndex) {
  using extract::points::ScoreSegmentation;
  // Identical up to renaming: 1; unassigned truth points are not scored.
  auto s = ScoreSegmentation({5, 5, 7, 7, 9, 3}, {0, 0, 1, 1, 2, -1});
  EXPECT_DOUBLE_EQ(s.ari, 1.0);
  EXPECT_EQ(s.scored_points, 5u);
  EXPECT_DOUBLE_EQ(s.mean_iou, 1.0);
  // Truth a a a b b b c c c against found 0 0 1 1 1 1 2 2 0, by hand: the
  // contingency table's cells 2,1 | 3 | 2,1 give sum C(n_ij, 2) = 1 + 3 + 1 = 5;
  // rows 3 x C(3, 2) = 9; columns of 3, 4, 2 give 3 + 6 + 1 = 10; expected
  // 9 x 10 / C(9, 2) = 2.5; maximum (9 + 10) / 2 = 9.5.
  auto h = ScoreSegmentation({0, 0, 1, 1, 1, 1, 2, 2, 0}, {0, 0, 0, 1, 1, 1, 2, 2, 2});
  EXPECT_NEAR(h.ari, (5 - 2.5) / (9.5 - 2.5), 1e-12);
}

// Four cubes scanned alike, one with a hole in its top: the consensus model
// of the label their faces share fills it from the others.
TEST(PointsComplete, ConsensusFillsAHoleFromTheOtherMembersOfItsLabel) {
  namespace pts = extract::points;
  PointCloud c;
  std::vector<Point> removed;
  uint64_t state = 12345;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / 9007199254740992.0;
  };
  for (int cube = 0; cube < 4; ++cube) {
    float x0 = float(cube) * 5;
    for (int face = 0; face < 6; ++face)
      for (int i = 0; i < 3000; ++i) {
        float a = float(2 * uniform()), b = float(2 * uniform());
        int axis = face / 2;
        float side = face % 2 ? 2.0f : 0.0f;
        Point p{0, 0, 0};
        p[size_t(axis)] = side;
        p[size_t((axis + 1) % 3)] = a;
        p[size_t((axis + 2) % 3)] = b;
        p[0] += x0;
        bool hole = cube == 0 && axis == 2 && side == 2 && std::hypot(p[0] - 1.0f, p[1] - 1.0f) < 0.5f;
        (hole ? removed : c.xyz).push_back(p);
      }
  }
  ASSERT_GT(removed.size(), 300u);
  pts::IcpCache cache;
  pts::CloudSegmentation seg = pts::SegmentCloud(c, pts::CloudParams{}, &cache);
  EXPECT_GE(seg.components.size(), 24u);  // a face each, and a few strips along edges
  EXPECT_LE(seg.labels, int(seg.components.size()) - 20);  // the squares are one shape, however turned
  pts::CompletionOptions only_consensus;
  only_consensus.holes = false;
  pts::Completion done = pts::Complete(c, seg, only_consensus, &cache);
  EXPECT_GT(done.consensus_points, 0u);
  EXPECT_GT(cache.hits(), 0u);  // completion aligns the pairs labelling aligned
  PointIndex filled(done.cloud.xyz);
  size_t recalled = 0;
  for (const Point& p : removed) {
    double d;
    filled.Nearest(p, d);
    recalled += d <= 2 * seg.spacing ? 1 : 0;
  }
  EXPECT_GE(double(recalled) / double(removed.size()), 0.9);
  // Every added point lies on a cube's surface.
  for (size_t i = c.size(); i < done.cloud.size(); ++i) {
    const Point& p = done.cloud.xyz[i];
    double lx = double(p[0]) - 5.0 * std::round((double(p[0]) - 1.0) / 5.0), y = p[1], z = p[2];
    double to_face = std::min({std::abs(lx), std::abs(lx - 2), std::abs(y), std::abs(y - 2), std::abs(z), std::abs(z - 2)});
    ASSERT_LT(to_face, 0.05) << i;
  }
}

}  // namespace
}  // namespace sg::points

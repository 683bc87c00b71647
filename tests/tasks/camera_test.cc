// The shared camera: rasterised depth against analytic depth, segmentation, sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "camera.h"
#include "equivbench/geometry.h"
#include "farthest_point.h"

using namespace equivbench;

namespace {

// A square in the plane z = h, as two triangles.
void append_plane(double half, double h, int32_t label, TriangleSoup* soup) {
  const float v[6][3] = {{-float(half), -float(half), float(h)}, {float(half), -float(half), float(h)},
                         {float(half), float(half), float(h)},   {-float(half), -float(half), float(h)},
                         {float(half), float(half), float(h)},   {-float(half), float(half), float(h)}};
  for (const auto& p : v) soup->vertices.insert(soup->vertices.end(), p, p + 3);
  soup->labels.insert(soup->labels.end(), {label, label});
}

// Depth along the optical axis of the ray through pixel (u, v) hitting the plane z = h.
double analytic_plane_depth(const CameraModel& cam, int u, int v, double h) {
  const double x = (u + 0.5 - cam.cx) / cam.focal, y = (v + 0.5 - cam.cy) / cam.focal;
  const geo::Vec3 dir = geo::add(cam.forward, geo::add(geo::scale(cam.right, x), geo::scale(cam.down, y)));  // z = 1
  const double t = (h - cam.eye[2]) / dir[2];
  return t;  // the camera-frame z of the hit, since dir has unit forward component
}

TEST(Rasterizer, PlaneDepthMatchesAnalyticDepthWithinAMillimetre) {
  Camera c = camera_from_spherical(0.3, -60.0 * geo::kPi / 180.0, 1.4, {0.05, -0.02, 0.1});
  CameraModel cam(c);
  TriangleSoup soup;
  append_plane(2.0, 0.0, kLabelCloth, &soup);
  DepthImage img;
  rasterize(cam, soup, &img);
  double worst = 0;
  int hits = 0;
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const float z = img.depth[v * img.width + u];
      ASSERT_TRUE(std::isfinite(z)) << "pixel " << u << "," << v << " missed a plane that fills the view";
      worst = std::max(worst, std::abs(z - analytic_plane_depth(cam, u, v, 0.0)));
      ++hits;
    }
  EXPECT_EQ(hits, 256 * 256);
  EXPECT_LT(worst, 1e-3);
}

TEST(Rasterizer, BoxTopFaceDepthIsExactAndNearerSurfacesWin) {
  // looking straight down on a box of height 0.2 standing on a plane
  Camera c;
  c.eye = {0, 0, 2};
  c.target = {0, 0, 0};
  c.up = {0, 1, 0};
  CameraModel cam(c);
  TriangleSoup soup;
  append_plane(2.0, 0.0, kLabelNone + 7, &soup);
  Pose p;
  p.position = {0, 0, 0.1};
  geo::append_box(p, {0.1, 0.1, 0.1}, kLabelBox, &soup);
  DepthImage img;
  rasterize(cam, soup, &img);
  const int centre = 128 * 256 + 128;
  EXPECT_EQ(img.labels[centre], kLabelBox);
  EXPECT_NEAR(img.depth[centre], 1.8, 1e-4);  // the top face at z = 0.2
  EXPECT_EQ(img.labels[5 * 256 + 5], 7);      // the plane around it
  EXPECT_NEAR(img.depth[5 * 256 + 5], 2.0, 1e-4);
}

TEST(Rasterizer, SegmentationKeepsExactlyTheTaskObjects) {
  Camera c = camera_from_spherical(0.0, -75.0 * geo::kPi / 180.0, 1.0, {0, 0, 0.1});
  CameraModel cam(c);
  TriangleSoup soup;
  append_plane(0.2, 0.0, kLabelCloth, &soup);                    // kept
  geo::append_sphere({0, 0, 0.05}, 0.03, kLabelGripper, &soup);  // occludes, dropped
  Pose p;
  p.position = {0.3, 0, 0.05};
  geo::append_box(p, {0.05, 0.05, 0.05}, kLabelBox, &soup);  // not in the segment set
  DepthImage img;
  rasterize(cam, soup, &img);
  const auto pts = unproject_segments(cam, img, {kLabelCloth});
  ASSERT_GT(pts.size(), 300u);
  for (size_t i = 0; i < pts.size(); i += 3) {
    EXPECT_NEAR(pts[i + 2], 0.0, 1e-3) << "a kept point is not on the cloth";
    EXPECT_LE(std::abs(pts[i]), 0.2 + 1e-3);
    EXPECT_GT(std::hypot(pts[i], pts[i + 1]), 0.0);  // the sphere occludes the centre, never adds to it
  }
  std::set<int32_t> labels(img.labels.begin(), img.labels.end());
  EXPECT_TRUE(labels.count(kLabelGripper) && labels.count(kLabelBox));  // rendered, then dropped
}

// The vectorised sampler picks exactly the reference loop's points, ties included: a random cloud, a
// grid (many equal distances) and a cloud of repeated points; the benchmark runs it on real clouds.
TEST(Sampling, FarthestPointIsTheReferenceLoopsChoiceIndexForIndex) {
  std::vector<std::vector<float>> clouds;
  Rng rng(7, "points");
  std::vector<float> random_cloud;
  for (int i = 0; i < 3000 * 3; ++i) random_cloud.push_back(static_cast<float>(rng.uniform(-0.3, 0.3)));
  clouds.push_back(random_cloud);
  std::vector<float> grid;
  for (int i = 0; i < 600; ++i) grid.insert(grid.end(), {0.01f * (i % 30), 0.01f * (i / 30), 0.f});
  clouds.push_back(grid);
  std::vector<float> repeated;
  for (int i = 0; i < 400; ++i) repeated.insert(repeated.end(), {float(i % 7), float(i % 3), 1.f});  // 21 distinct
  clouds.push_back(repeated);
  for (size_t c = 0; c < clouds.size(); ++c) {
    const int m = static_cast<int>(clouds[c].size() / 3);
    for (int n : {1, 64, m - 1})
      for (int first : {0, m / 2, m - 1})
        ASSERT_EQ(farthest_point_indices(clouds[c], n, first), farthest_point_indices_reference(clouds[c], n, first))
            << "cloud " << c << ", n " << n << ", first " << first;
  }
}

TEST(Sampling, FarthestPointAndRandomAreSeededAndPadWhenShort) {
  std::vector<float> pts;
  for (int i = 0; i < 500; ++i) pts.insert(pts.end(), {float(i % 25), float(i / 25), 0.f});
  Rng a(1, "points"), b(1, "points"), c(2, "points");
  const auto fa = downsample(pts, 64, "fps", a), fb = downsample(pts, 64, "fps", b), fc = downsample(pts, 64, "fps", c);
  EXPECT_EQ(fa, fb);
  EXPECT_NE(fa, fc);
  ASSERT_EQ(fa.size(), 64u * 3);
  std::set<std::pair<float, float>> unique;
  for (size_t i = 0; i < fa.size(); i += 3) unique.insert({fa[i], fa[i + 1]});
  EXPECT_EQ(unique.size(), 64u);  // FPS never repeats while points remain
  Rng r(3, "points");
  const auto padded = downsample(std::vector<float>(pts.begin(), pts.begin() + 30), 16, "random", r);
  EXPECT_EQ(padded.size(), 16u * 3);
  Rng s(3, "points");
  const auto few = downsample(std::vector<float>(pts.begin(), pts.begin() + 30), 20, "fps", s);
  EXPECT_EQ(few.size(), 20u * 3);  // 10 points, filled up by repeats
}

}  // namespace

namespace {

// Cloud files are checked before PCL reads them: garbage and a header promising more points than the
// file holds are refused with the file named, fast; a saved cloud reads back.
TEST(CloudFiles, GarbageAndTruncatedFilesAreRefusedAndASavedCloudReadsBack) {
  const std::string dir = ::testing::TempDir();
  std::vector<float> points;
  auto expect_refused = [&](const std::string& name, const std::string& bytes, const std::string& reason) {
    std::ofstream(dir + name, std::ios::binary) << bytes;
    const Status s = load_cloud(dir + name, &points);
    EXPECT_FALSE(s.ok) << name;
    EXPECT_NE(s.message.find(reason), std::string::npos) << s.message;
  };
  expect_refused("garbage.pcd", std::string("\x13\x37\xff\x00 random bytes \x01\x02", 20),
                 "garbage.pcd: no DATA line in its header");
  expect_refused("huge.pcd",
                 "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000000\n"
                 "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1000000000\nDATA binary\n",
                 "promises 1000000000 points");
  expect_refused("huge.ply",
                 "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
                 "property float y\nproperty float z\nend_header\n",
                 "promises 1000000000 points");
  // valid ASCII files of both formats read (the checks do not refuse what PCL reads)
  std::ofstream(dir + "two.pcd") << "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                                    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  ASSERT_TRUE(load_cloud(dir + "two.pcd", &points).ok);
  EXPECT_EQ(points, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  std::ofstream(dir + "two.ply") << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                    "property float z\nend_header\n1 2 3\n4 5 6\n";
  ASSERT_TRUE(load_cloud(dir + "two.ply", &points).ok);
  EXPECT_EQ(points, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  const std::vector<float> saved = {0.1f, 0.2f, 0.3f, -1.f, 2.f, 0.5f};
  ASSERT_TRUE(save_pcd(dir + "ok.pcd", saved).ok);
  ASSERT_TRUE(load_cloud(dir + "ok.pcd", &points).ok);
  EXPECT_EQ(points, saved);
}

}  // namespace

// The link-stretch diagnostic against hand-computed meshes: a stretched square, a rigid motion (no
// stretch), and the files it must refuse.
#include "mesh_stretch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "equivbench/dataset.h"

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

// A unit square as two triangles (0, 1, 2) and (0, 2, 3): five links, one of them the diagonal.
const std::vector<int32_t> kSquare = {0, 1, 2, 0, 2, 3};
const std::vector<float> kUnitSquare = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};

PretrainMember two_frames(const std::vector<float>& second) {
  PretrainMember m;
  m.frames = 2;
  m.points = 1;
  m.vertices = 4;
  m.points_xyz.assign(2 * 3, 0.f);
  m.mesh_xyz = kUnitSquare;
  m.mesh_xyz.insert(m.mesh_xyz.end(), second.begin(), second.end());
  return m;
}

std::string write_dataset(const std::string& name, const std::vector<PretrainMember>& members,
                          const std::vector<int32_t>& triangles) {
  const fs::path dir = fs::temp_directory_path() / ("eb_stretch_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  DatasetWriter w;
  EXPECT_TRUE(w.open(path, {}).ok);
  for (size_t m = 0; m < members.size(); ++m) EXPECT_TRUE(w.write_member(0, static_cast<int>(m), members[m]).ok);
  if (!triangles.empty()) {
    EXPECT_TRUE(w.write_mesh_triangles(triangles).ok);
  }
  EXPECT_TRUE(w.close().ok);
  return path;
}

}  // namespace

TEST(LinkStretch, MatchesAHandComputedStretchAndIgnoresRigidMotion) {
  // member 0: x scaled by 1.1, so the two x links stretch 10 %, the diagonal sqrt(2.21 / 2) - 1, the y links
  // not at all; member 1: the square turned by 30 degrees about z and moved, no stretch
  std::vector<float> scaled = kUnitSquare, moved;
  for (int v = 0; v < 4; ++v) scaled[3 * v] *= 1.1f;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  for (int v = 0; v < 4; ++v) {
    const double x = kUnitSquare[3 * v], y = kUnitSquare[3 * v + 1];
    moved.insert(moved.end(), {static_cast<float>(c * x - s * y + 0.3), static_cast<float>(s * x + c * y - 0.2), 0.5f});
  }
  const std::string path = write_dataset("square.h5", {two_frames(scaled), two_frames(moved)}, kSquare);
  LinkStretch st;
  ASSERT_TRUE(measure_link_stretch(path, &st).ok);
  EXPECT_EQ(st.members, 2);
  EXPECT_EQ(st.frames, 4);
  EXPECT_EQ(st.links, 5);
  const double diagonal = std::sqrt(2.21 / 2) - 1;
  EXPECT_NEAR(st.mean, (0.1 + 0.1 + diagonal) / 5 / 4, 1e-6);  // one stretched frame of four
  EXPECT_NEAR(st.max, 0.1, 1e-6);
  EXPECT_NEAR(st.p95_frame_max, 0.1, 1e-6);  // nearest rank: the 4th of 4 sorted frame maxima
}

TEST(LinkStretch, RefusesFilesItCannotMeasureNamingThem) {
  LinkStretch st;
  const std::string no_triangles = write_dataset("bare.h5", {two_frames(kUnitSquare)}, {});
  Status s = measure_link_stretch(no_triangles, &st);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find(no_triangles), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("mesh_triangles"), std::string::npos) << s.message;

  const std::string past_the_mesh = write_dataset("past.h5", {two_frames(kUnitSquare)}, {0, 1, 4});
  s = measure_link_stretch(past_the_mesh, &st);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("indexes past the 4 mesh vertices"), std::string::npos) << s.message;

  PretrainMember m = two_frames(kUnitSquare);
  m.mesh_xyz[3] = 0;  // vertex 1 on vertex 0 in the first frame
  const std::string degenerate = write_dataset("degenerate.h5", {m}, kSquare);
  s = measure_link_stretch(degenerate, &st);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("zero length"), std::string::npos) << s.message;

  s = measure_link_stretch(no_triangles + ".missing", &st);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("not found"), std::string::npos) << s.message;
}

// Datasets round-trip through HDF5, and a damaged file is refused with a message naming it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "equivbench/dataset.h"

namespace fs = std::filesystem;
using namespace equivbench;

namespace {

fs::path temp_dir(const char* name) {
  fs::path d = fs::temp_directory_path() / (std::string(name) + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

DemoRecord make_demo(int T, int N, float base) {
  DemoRecord d;
  d.steps = T;
  d.points = N;
  d.effectors = 2;
  for (int i = 0; i < T * N * 3; ++i) d.obs_points.push_back(base + 0.001f * i);
  for (int i = 0; i < T * 6; ++i) d.obs_ee_pos.push_back(base - i);
  for (int i = 0; i < T * 2; ++i) d.obs_gripper.push_back(i % 2);
  for (int i = 0; i < T * 2; ++i) d.obs_attached.push_back(static_cast<uint8_t>(i % 3 == 0));
  for (int i = 0; i < T * 8; ++i) d.actions.push_back(0.01f * i);
  for (int i = 0; i < T; ++i) d.rewards.push_back(0.1f * i);
  d.attrs.numbers["final_reward"] = 0.95;
  d.attrs.texts["setup"] = "original";
  return d;
}

TEST(Dataset, DemosAndPretrainSamplesRoundTrip) {
  const fs::path dir = temp_dir("eb_dataset");
  const std::string path = (dir / "d.h5").string();
  {
    DatasetWriter w;
    Attributes a;
    a.texts["task"] = "fixture";
    ASSERT_TRUE(w.open(path, a).ok);
    ASSERT_TRUE(w.write_demo(make_demo(5, 16, 1.0f)).ok);
    ASSERT_TRUE(w.write_demo(make_demo(3, 16, 2.0f)).ok);
    PretrainMember m;
    m.frames = 2;
    m.points = 4;
    m.vertices = 3;
    m.points_xyz.assign(2 * 4 * 3, 0.5f);
    m.mesh_xyz.assign(2 * 3 * 3, 0.25f);
    ASSERT_TRUE(w.write_member(0, 0, m).ok);
    ASSERT_TRUE(w.write_member(0, 1, m).ok);
    ASSERT_TRUE(w.close().ok);
  }
  DatasetReader r;
  ASSERT_TRUE(r.open(path).ok);
  EXPECT_EQ(r.file_attributes().texts.at("task"), "fixture");
  ASSERT_EQ(r.num_demos(), 2);
  DemoRecord d;
  ASSERT_TRUE(r.read_demo(1, &d).ok);
  const DemoRecord want = make_demo(3, 16, 2.0f);
  EXPECT_EQ(d.steps, 3);
  EXPECT_EQ(d.points, 16);
  EXPECT_EQ(d.obs_points, want.obs_points);
  EXPECT_EQ(d.actions, want.actions);
  EXPECT_EQ(d.obs_attached, want.obs_attached);
  EXPECT_DOUBLE_EQ(d.attrs.numbers.at("final_reward"), 0.95);
  EXPECT_EQ(d.attrs.numbers.at("num_samples"), 3);
  ASSERT_EQ(r.num_groups(), 1);
  EXPECT_EQ(r.group_size(0), 2);
  PretrainMember m;
  ASSERT_TRUE(r.read_member(0, 1, &m).ok);
  EXPECT_EQ(m.frames, 2);
  EXPECT_EQ(m.vertices, 3);
  fs::remove_all(dir);
}

TEST(Dataset, TruncatedFileIsRefusedWithItsName) {
  const fs::path dir = temp_dir("eb_dataset_trunc");
  const std::string path = (dir / "d.h5").string();
  {
    DatasetWriter w;
    ASSERT_TRUE(w.open(path, {}).ok);
    for (int i = 0; i < 4; ++i) ASSERT_TRUE(w.write_demo(make_demo(20, 256, float(i))).ok);
    ASSERT_TRUE(w.close().ok);
  }
  fs::resize_file(path, fs::file_size(path) / 2);
  DatasetReader r;
  Status s = r.open(path);
  if (s.ok) {  // the superblock may survive: then reading the demos must fail
    bool any_failed = false;
    for (int i = 0; i < 4 && !any_failed; ++i) {
      DemoRecord d;
      Status rs = r.read_demo(i, &d);
      any_failed = !rs.ok;
      if (!rs.ok) {
        EXPECT_NE(rs.message.find(path), std::string::npos) << rs.message;
      }
    }
    EXPECT_TRUE(any_failed || r.num_demos() < 4);
  } else {
    EXPECT_NE(s.message.find(path), std::string::npos) << s.message;
  }
  fs::remove_all(dir);
}

TEST(Dataset, MissingAndForeignFilesAreRefused) {
  DatasetReader r;
  Status s = r.open("/nonexistent/x.h5");
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("/nonexistent/x.h5"), std::string::npos);
  const fs::path dir = temp_dir("eb_dataset_foreign");
  const std::string text = (dir / "t.h5").string();
  std::ofstream(text) << "not hdf5";
  s = r.open(text);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("not a readable HDF5 file"), std::string::npos) << s.message;
  fs::remove_all(dir);
}

}  // namespace

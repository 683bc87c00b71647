// Datasets on disk (HDF5): demonstrations in robomimic's layout and pre-training samples
// (docs/design/tasks.md section 9; docs/datasets.md). Shared by the harness (writing) and every policy plugin
// (reading), so the schema lives in exactly one place. Link EquivBench::dataset.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "equivbench/plugin.h"

namespace equivbench {

constexpr int kDatasetSchemaVersion = 1;

// Attributes of an episode, a group or the file: numbers and texts.
struct Attributes {
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> texts;
};

// One demonstration (or recorded rollout): T steps, N points, E end-effectors.
struct DemoRecord {
  int steps = 0, points = 0, effectors = 2;
  std::vector<float> obs_points;      // [T, N, 3]
  std::vector<float> obs_ee_pos;      // [T, E, 3]
  std::vector<float> obs_gripper;     // [T, E]
  std::vector<uint8_t> obs_attached;  // [T, E]
  std::vector<float> actions;         // [T, 4E]
  std::vector<float> rewards;         // [T]
  Attributes attrs;
};

// One member of a pre-training group: F frames of a partial cloud and the complete mesh vertices.
struct PretrainMember {
  int frames = 0, points = 0, vertices = 0;
  std::vector<float> points_xyz;  // [F, N, 3]
  std::vector<float> mesh_xyz;    // [F, V, 3]
  Attributes attrs;
};

// Streams records to disk: one episode in memory at a time. Write to a temporary path and rename
// after close() (the harness does that), so a killed writer never leaves a complete-looking file.
class DatasetWriter {
 public:
  DatasetWriter();
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  Status open(const std::string& path, const Attributes& file_attrs);
  Status write_demo(const DemoRecord& demo);                                 // data/demo_<i>, i = 0, 1, ...
  Status write_member(int group, int member, const PretrainMember& sample);  // pretrain/group_g/member_m
  Status write_mesh_triangles(const std::vector<int32_t>& triangles);        // once, at the root
  Status close();                                                            // writes data.total and flushes

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class DatasetReader {
 public:
  DatasetReader();
  ~DatasetReader();
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;

  // Refuses a missing, truncated or foreign file with a message naming it.
  Status open(const std::string& path);
  const Attributes& file_attributes() const;
  int num_demos() const;
  Status read_demo(int index, DemoRecord* demo) const;
  int num_groups() const;
  int group_size(int group) const;
  Status read_member(int group, int member, PretrainMember* sample) const;
  // The triangles over the members' mesh vertices, [M * 3]; empty (and success) when the task has none.
  Status read_mesh_triangles(std::vector<int32_t>* triangles) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace equivbench

// The shared camera: depth by z-buffer rasterisation of a backend's labelled triangles, segmentation,
// unprojection to the world frame, voxel pre-filter and down-sampling (docs/design/tasks.md 2.5, docs/design/physics.md
// 8-9). Every simulation backend gets the same observations from the same triangles.
#pragma once

#include <array>
#include <vector>

#include "equivbench/interfaces.h"
#include "equivbench/random.h"

namespace equivbench {

// Camera frame: x right, y down, z forward (the optical axis).
struct CameraModel {
  std::array<double, 3> eye, right, down, forward;
  double focal = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  double near_plane = 0.01, far_plane = 100.0;
  explicit CameraModel(const Camera& camera);
  std::array<double, 3> to_camera(const std::array<double, 3>& world) const;
  std::array<double, 3> to_world(const std::array<double, 3>& cam) const;
};

// Camera pose from yaw psi_c, pitch beta (negative looks down), distance d and target q:
// eye = q + d (sin psi_c cos beta, -cos psi_c cos beta, -sin beta), world up +z.
Camera camera_from_spherical(double yaw, double pitch, double distance, const std::array<double, 3>& target);

struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> depth;     // camera-frame z; +inf where nothing was hit
  std::vector<int32_t> labels;  // segmentation label of the nearest triangle; kLabelNone elsewhere
};

// Perspective-correct z-buffer over world triangles; no back-face culling (cloth is two-sided);
// triangles crossing the near plane are dropped.
void rasterize(const CameraModel& camera, const TriangleSoup& soup, DepthImage* image);

// World points of the pixels whose label is in `segments`.
std::vector<float> unproject_segments(const CameraModel& camera, const DepthImage& image,
                                      const std::vector<int32_t>& segments);

// Down-samples to exactly n points (fps: farthest-point with the first point drawn from `rng`;
// random: uniform without replacement); fewer than n are padded by repeats drawn with replacement.
std::vector<float> downsample(const std::vector<float>& points, int n, const std::string& sampler, Rng& rng);

// PCL VoxelGrid with cubic leaf `leaf` (metres).
std::vector<float> voxel_filter(const std::vector<float>& points, double leaf);

// Symmetric mean nearest-point distance between clouds (n*3 each): each point's distance to the other
// cloud's nearest point, averaged one way, then the two ways averaged. Brute force, for diagnostics.
double chamfer_distance(const std::vector<float>& a, const std::vector<float>& b);

// Writes points (n*3) as a binary PCD file (opens in pcl_viewer and CloudCompare).
Status save_pcd(const std::string& path, const std::vector<float>& points);

// Reads a cloud from a .pcd or .ply file (xyz only).
Status load_cloud(const std::string& path, std::vector<float>* points);

// The whole pipeline for one observation of a simulated scene.
class CameraPipeline {
 public:
  Status observe(const Backend& backend, const EpisodeScene& scene, Rng& points_rng, Observation* obs);
  const DepthImage& last_image() const { return image_; }
  const std::vector<float>& last_raw_points() const { return raw_; }  // segmented, before sampling

 private:
  TriangleSoup soup_;
  DepthImage image_;
  std::vector<float> raw_;
};

}  // namespace equivbench

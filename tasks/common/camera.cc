#include "camera.h"

#include "farthest_point.h"

#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "cloud_file.h"
#include "equivbench/geometry.h"

namespace equivbench {

using geo::Vec3;

CameraModel::CameraModel(const Camera& c) {
  eye = c.eye;
  forward = geo::normalized(geo::sub(c.target, c.eye));
  right = geo::normalized(geo::cross(forward, c.up));
  down = geo::cross(forward, right);
  width = c.width;
  height = c.height;
  // the same field of view vertically and horizontally on a square image
  focal = 0.5 * height / std::tan(0.5 * c.fov_deg * geo::kPi / 180.0);
  cx = 0.5 * width;
  cy = 0.5 * height;
}

Vec3 CameraModel::to_camera(const Vec3& w) const {
  const Vec3 r = geo::sub(w, eye);
  return {geo::dot(r, right), geo::dot(r, down), geo::dot(r, forward)};
}

Vec3 CameraModel::to_world(const Vec3& c) const {
  return geo::add(eye, geo::add(geo::scale(right, c[0]), geo::add(geo::scale(down, c[1]), geo::scale(forward, c[2]))));
}

Camera camera_from_spherical(double yaw, double pitch, double distance, const std::array<double, 3>& target) {
  Camera c;
  c.target = target;
  c.eye = {target[0] + distance * std::sin(yaw) * std::cos(pitch),
           target[1] - distance * std::cos(yaw) * std::cos(pitch), target[2] - distance * std::sin(pitch)};
  c.up = {0, 0, 1};
  return c;
}

void rasterize(const CameraModel& cam, const TriangleSoup& soup, DepthImage* img) {
  img->width = cam.width;
  img->height = cam.height;
  img->depth.assign(static_cast<size_t>(cam.width) * cam.height, std::numeric_limits<float>::infinity());
  img->labels.assign(img->depth.size(), kLabelNone);
  const size_t count = soup.labels.size();
  for (size_t t = 0; t < count; ++t) {
    double sx[3], sy[3], iz[3];
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const float* v = &soup.vertices[9 * t + 3 * k];
      const Vec3 c = cam.to_camera({v[0], v[1], v[2]});
      if (c[2] < cam.near_plane || c[2] > cam.far_plane) {
        ok = false;
        break;
      }
      sx[k] = cam.focal * c[0] / c[2] + cam.cx;
      sy[k] = cam.focal * c[1] / c[2] + cam.cy;
      iz[k] = 1.0 / c[2];
    }
    if (!ok) continue;
    const double area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
    if (std::abs(area) < 1e-12) continue;
    // pixels whose centre (u + 0.5, v + 0.5) may fall inside
    const int u0 = std::max(0, static_cast<int>(std::floor(std::min({sx[0], sx[1], sx[2]}) - 0.5)));
    const int u1 = std::min(cam.width - 1, static_cast<int>(std::ceil(std::max({sx[0], sx[1], sx[2]}) - 0.5)));
    const int v0 = std::max(0, static_cast<int>(std::floor(std::min({sy[0], sy[1], sy[2]}) - 0.5)));
    const int v1 = std::min(cam.height - 1, static_cast<int>(std::ceil(std::max({sy[0], sy[1], sy[2]}) - 0.5)));
    const int32_t label = soup.labels[t];
    for (int v = v0; v <= v1; ++v) {
      const double py = v + 0.5;
      for (int u = u0; u <= u1; ++u) {
        const double px = u + 0.5;
        // edge functions as barycentric weights (either winding)
        double w0 = ((sx[1] - px) * (sy[2] - py) - (sx[2] - px) * (sy[1] - py)) / area;
        double w1 = ((sx[2] - px) * (sy[0] - py) - (sx[0] - px) * (sy[2] - py)) / area;
        double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double inv_z = w0 * iz[0] + w1 * iz[1] + w2 * iz[2];  // 1/z is linear in screen space
        const float z = static_cast<float>(1.0 / inv_z);
        const size_t idx = static_cast<size_t>(v) * cam.width + u;
        if (z < img->depth[idx]) {
          img->depth[idx] = z;
          img->labels[idx] = label;
        }
      }
    }
  }
}

std::vector<float> unproject_segments(const CameraModel& cam, const DepthImage& img,
                                      const std::vector<int32_t>& segments) {
  std::vector<float> out;
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const size_t idx = static_cast<size_t>(v) * img.width + u;
      if (std::find(segments.begin(), segments.end(), img.labels[idx]) == segments.end()) continue;
      const double z = img.depth[idx];
      const Vec3 w = cam.to_world({(u + 0.5 - cam.cx) * z / cam.focal, (v + 0.5 - cam.cy) * z / cam.focal, z});
      out.insert(out.end(), {static_cast<float>(w[0]), static_cast<float>(w[1]), static_cast<float>(w[2])});
    }
  return out;
}

double chamfer_distance(const std::vector<float>& a, const std::vector<float>& b) {
  auto one_way = [](const std::vector<float>& p, const std::vector<float>& q) {
    double sum = 0;
    for (size_t i = 0; i < p.size(); i += 3) {
      double best = 1e300;
      for (size_t j = 0; j < q.size(); j += 3) {
        const double dx = p[i] - q[j], dy = p[i + 1] - q[j + 1], dz = p[i + 2] - q[j + 2];
        best = std::min(best, dx * dx + dy * dy + dz * dz);
      }
      sum += std::sqrt(best);
    }
    return sum / static_cast<double>(p.size() / 3);
  };
  return 0.5 * (one_way(a, b) + one_way(b, a));
}

std::vector<float> voxel_filter(const std::vector<float>& points, double leaf) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
  in->resize(points.size() / 3);
  for (size_t i = 0; i < in->size(); ++i) (*in)[i] = pcl::PointXYZ(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
  pcl::PointCloud<pcl::PointXYZ> out;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in);
  const float l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  grid.filter(out);
  std::vector<float> result;
  result.reserve(out.size() * 3);
  for (const auto& p : out) result.insert(result.end(), {p.x, p.y, p.z});
  return result;
}

std::vector<float> downsample(const std::vector<float>& points, int n, const std::string& sampler, Rng& rng) {
  const int m = static_cast<int>(points.size() / 3);
  std::vector<int> chosen;
  if (m <= n) {
    for (int i = 0; i < m; ++i) chosen.push_back(i);
  } else if (sampler == "random") {
    // partial Fisher-Yates with the episode's points stream (never std::rand)
    std::vector<int> idx(m);
    for (int i = 0; i < m; ++i) idx[i] = i;
    for (int i = 0; i < n; ++i) std::swap(idx[i], idx[i + static_cast<int>(rng.below(m - i))]);
    chosen.assign(idx.begin(), idx.begin() + n);
  } else {
    chosen = farthest_point_indices(points, n, static_cast<int>(rng.below(m)));
  }
  std::vector<float> out;
  out.reserve(3 * static_cast<size_t>(n));
  for (int i : chosen) out.insert(out.end(), points.begin() + 3 * i, points.begin() + 3 * i + 3);
  // too few points: fill up by repeats drawn uniformly with replacement
  while (m > 0 && static_cast<int>(out.size() / 3) < n) {
    const int i = static_cast<int>(rng.below(m));
    out.insert(out.end(), points.begin() + 3 * i, points.begin() + 3 * i + 3);
  }
  return out;
}

Status save_pcd(const std::string& path, const std::vector<float>& points) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.resize(points.size() / 3);
  for (size_t i = 0; i < cloud.size(); ++i)
    cloud[i] = pcl::PointXYZ(points[3 * i], points[3 * i + 1], points[3 * i + 2]);
  if (cloud.empty()) cloud.push_back(pcl::PointXYZ(0, 0, 0));  // PCL refuses to write an empty cloud
  if (pcl::io::savePCDFileBinary(path, cloud) != 0) return Status::error(path + ": cannot write PCD");
  return Status::success();
}

Status load_cloud(const std::string& path, std::vector<float>* points) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (Status s = check_cloud_file(path); !s) return s;
  const bool pcd = path.substr(path.rfind('.')) == ".pcd";
  const int rc = pcd ? pcl::io::loadPCDFile(path, cloud) : pcl::io::loadPLYFile(path, cloud);
  if (rc != 0) return Status::error(path + ": cannot read the point cloud");
  points->clear();
  for (const auto& p : cloud) points->insert(points->end(), {p.x, p.y, p.z});
  return Status::success();
}

Status CameraPipeline::observe(const Backend& backend, const EpisodeScene& scene, Rng& rng, Observation* obs) {
  soup_.clear();
  backend.triangles(&soup_);
  CameraModel cam(scene.camera);
  rasterize(cam, soup_, &image_);
  raw_ = unproject_segments(cam, image_, scene.segments);
  std::vector<float> pts = raw_;
  if (scene.voxel && !pts.empty())
    pts = voxel_filter(pts, 0.004 * geo::distance(scene.camera.eye, scene.camera.target));
  obs->points = downsample(pts, scene.n_points, scene.sampler, rng);
  return Status::success();
}

}  // namespace equivbench

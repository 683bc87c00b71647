#include "picture.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace equivbench {

RgbImage label_picture(const DepthImage& img) {
  static const unsigned char colours[][3] = {{255, 255, 255}, {70, 130, 230}, {200, 120, 60}, {230, 190, 60},
                                             {90, 180, 90},   {200, 60, 60},  {150, 80, 200}};
  float zmin = std::numeric_limits<float>::infinity(), zmax = 0;
  for (float z : img.depth)
    if (std::isfinite(z)) {
      zmin = std::min(zmin, z);
      zmax = std::max(zmax, z);
    }
  RgbImage out{img.width, img.height, std::vector<uint8_t>(static_cast<size_t>(img.width) * img.height * 3)};
  for (size_t i = 0; i < img.depth.size(); ++i) {
    const int label = std::clamp(img.labels[i], 0, 6);
    double shade = 1.0;
    if (label != 0 && zmax > zmin) shade = 1.0 - 0.5 * (img.depth[i] - zmin) / (zmax - zmin);
    for (int c = 0; c < 3; ++c) out.rgb[3 * i + c] = static_cast<uint8_t>(colours[label][c] * shade);
  }
  return out;
}

Status write_png(const std::string& path, const RgbImage& img) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Status::error(path + ": cannot create");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    return Status::error(path + ": PNG encoding failed");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, img.width, img.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < img.height; ++y)
    png_write_row(png, const_cast<png_bytep>(&img.rgb[static_cast<size_t>(y) * img.width * 3]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  return Status::success();
}

Status write_label_png(const std::string& path, const DepthImage& image) {
  return write_png(path, label_picture(image));
}

namespace {

void put(RgbImage* im, int x, int y, const uint8_t (&c)[3]) {
  if (x < 0 || y < 0 || x >= im->width || y >= im->height) return;
  uint8_t* p = &im->rgb[3 * (static_cast<size_t>(y) * im->width + x)];
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

// The glyphs a frame's caption needs, 5 columns x 7 rows, one byte a row (bit 4 is the left column).
const std::map<char, std::array<uint8_t, 7>>& glyphs() {
  static const std::map<char, std::array<uint8_t, 7>> g = {
      {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},      {'2', {14, 17, 1, 2, 4, 8, 31}},
      {'3', {30, 1, 1, 14, 1, 1, 30}},     {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
      {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},       {'8', {14, 17, 17, 14, 17, 17, 14}},
      {'9', {14, 17, 17, 15, 1, 2, 12}},   {'.', {0, 0, 0, 0, 0, 12, 12}},      {'/', {1, 1, 2, 4, 8, 16, 16}},
      {'-', {0, 0, 0, 31, 0, 0, 0}},       {':', {0, 12, 12, 0, 12, 12, 0}},    {'=', {0, 0, 31, 0, 31, 0, 0}},
      {'a', {0, 0, 14, 1, 15, 17, 15}},    {'b', {16, 16, 30, 17, 17, 17, 30}}, {'c', {0, 0, 14, 16, 16, 17, 14}},
      {'d', {1, 1, 15, 17, 17, 17, 15}},   {'e', {0, 0, 14, 17, 31, 16, 14}},   {'f', {6, 9, 8, 28, 8, 8, 8}},
      {'g', {0, 15, 17, 17, 15, 1, 14}},   {'h', {16, 16, 22, 25, 17, 17, 17}}, {'i', {4, 0, 12, 4, 4, 4, 14}},
      {'j', {2, 0, 6, 2, 2, 18, 12}},      {'k', {16, 16, 18, 20, 24, 20, 18}}, {'l', {12, 4, 4, 4, 4, 4, 14}},
      {'m', {0, 0, 26, 21, 21, 17, 17}},   {'n', {0, 0, 22, 25, 17, 17, 17}},   {'o', {0, 0, 14, 17, 17, 17, 14}},
      {'p', {0, 0, 30, 17, 30, 16, 16}},   {'q', {0, 0, 15, 17, 15, 1, 1}},     {'r', {0, 0, 22, 25, 16, 16, 16}},
      {'s', {0, 0, 15, 16, 14, 1, 30}},    {'t', {8, 8, 28, 8, 8, 9, 6}},       {'u', {0, 0, 17, 17, 17, 19, 13}},
      {'v', {0, 0, 17, 17, 17, 10, 4}},    {'w', {0, 0, 17, 17, 21, 21, 10}},   {'x', {0, 0, 17, 10, 4, 10, 17}},
      {'y', {0, 0, 17, 17, 15, 1, 14}},    {'z', {0, 0, 31, 2, 4, 8, 31}},
  };
  return g;
}

}  // namespace

void draw_text(RgbImage* im, int x, int y, const std::string& text, int scale) {
  static const uint8_t ink[3] = {20, 20, 20}, paper[3] = {250, 250, 250};
  const int w = static_cast<int>(text.size()) * 6 * scale + 2 * scale, h = 9 * scale;
  for (int yy = y; yy < y + h; ++yy)
    for (int xx = x; xx < x + w; ++xx) put(im, xx, yy, paper);
  int cx = x + scale;
  for (char ch : text) {
    auto it = glyphs().find(ch);
    if (it != glyphs().end())
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 5; ++col)
          if (it->second[row] & (16 >> col))
            for (int sy = 0; sy < scale; ++sy)
              for (int sx = 0; sx < scale; ++sx) put(im, cx + col * scale + sx, y + scale + row * scale + sy, ink);
    cx += 6 * scale;
  }
}

RgbImage rollout_frame(const Camera& camera, const DepthImage* picture, const Observation& obs, int step, int horizon,
                       double reward) {
  RgbImage im;
  if (picture && picture->width > 0) {
    im = label_picture(*picture);
  } else {
    im = {camera.width, camera.height,
          std::vector<uint8_t>(static_cast<size_t>(camera.width) * camera.height * 3, 255)};
  }
  const CameraModel cam(camera);
  auto project = [&](double x, double y, double z, int* u, int* v) {
    const auto c = cam.to_camera({x, y, z});
    if (c[2] <= cam.near_plane) return false;
    *u = static_cast<int>(std::lround(cam.cx + cam.focal * c[0] / c[2]));
    *v = static_cast<int>(std::lround(cam.cy + cam.focal * c[1] / c[2]));
    return true;
  };
  static const uint8_t dot[3] = {30, 30, 30};
  for (int64_t i = 0; i < obs.num_points(); ++i) {
    int u, v;
    if (project(obs.points[3 * i], obs.points[3 * i + 1], obs.points[3 * i + 2], &u, &v)) put(&im, u, v, dot);
  }
  static const uint8_t effector[][3] = {{220, 30, 30}, {30, 60, 220}, {20, 150, 60}};
  for (int64_t e = 0; e < obs.num_effectors(); ++e) {
    int u, v;
    if (!project(obs.ee_pos[3 * e], obs.ee_pos[3 * e + 1], obs.ee_pos[3 * e + 2], &u, &v)) continue;
    const bool closed = e < static_cast<int64_t>(obs.gripper.size()) && obs.gripper[e] >= 0.5f;
    const auto& c = effector[e % 3];
    for (int dy = -6; dy <= 6; ++dy)
      for (int dx = -6; dx <= 6; ++dx) {
        const int r2 = dx * dx + dy * dy;
        if ((r2 <= 36 && r2 >= 16) || (closed && r2 < 16)) put(&im, u + dx, v + dy, c);
      }
  }
  char caption[64];
  std::snprintf(caption, sizeof caption, "step %d/%d  reward %.2f", step, horizon, reward);
  draw_text(&im, 2, 2, caption, im.width >= 400 ? 2 : 1);
  return im;
}

}  // namespace equivbench

#include "picture.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace equivbench {

Status write_label_png(const std::string& path, const DepthImage& img) {
  // one colour per label; nearer is brighter
  static const unsigned char colours[][3] = {{255, 255, 255}, {70, 130, 230}, {200, 120, 60}, {230, 190, 60},
                                             {90, 180, 90},   {200, 60, 60},  {150, 80, 200}};
  float zmin = std::numeric_limits<float>::infinity(), zmax = 0;
  for (float z : img.depth)
    if (std::isfinite(z)) {
      zmin = std::min(zmin, z);
      zmax = std::max(zmax, z);
    }
  std::vector<unsigned char> rgb(static_cast<size_t>(img.width) * img.height * 3);
  for (size_t i = 0; i < img.depth.size(); ++i) {
    const int label = std::clamp(img.labels[i], 0, 6);
    double shade = 1.0;
    if (label != 0 && zmax > zmin) shade = 1.0 - 0.5 * (img.depth[i] - zmin) / (zmax - zmin);
    for (int c = 0; c < 3; ++c) rgb[3 * i + c] = static_cast<unsigned char>(colours[label][c] * shade);
  }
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
  for (int y = 0; y < img.height; ++y) png_write_row(png, &rgb[static_cast<size_t>(y) * img.width * 3]);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  return Status::success();
}

}  // namespace equivbench

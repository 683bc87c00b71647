// Pictures of what a camera saw: segmentation labels as colours, shaded by depth, written as PNG
// (libpng); and the frames of rollout videos, with the observed cloud, the end effectors, the step and
// the reward drawn over that picture.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "camera.h"

namespace equivbench {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, 3 bytes a pixel
};

// One colour per label, nearer is brighter; the background white.
RgbImage label_picture(const DepthImage& image);
Status write_png(const std::string& path, const RgbImage& image);
Status write_label_png(const std::string& path, const DepthImage& image);

// A frame of a rollout video: the camera's picture (or a blank one of the camera's size when the
// backend observes by itself), the observed points as dark dots, each end effector as a ring (filled
// while its gripper is closed), and "step k/T  reward r" in the top-left corner.
RgbImage rollout_frame(const Camera& camera, const DepthImage* picture, const Observation& obs, int step, int horizon,
                       double reward);

// Draws text in a 5x7 pixel font (digits, lower-case letters, space and . / - : =), scaled by `scale`,
// on a light box so that it reads over any picture. Other characters are drawn as blanks.
void draw_text(RgbImage* image, int x, int y, const std::string& text, int scale = 2);

}  // namespace equivbench

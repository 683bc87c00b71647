// PNG pictures of what a camera saw: segmentation labels as colours, shaded by depth (libpng).
#pragma once

#include <string>

#include "camera.h"

namespace equivbench {

Status write_label_png(const std::string& path, const DepthImage& image);

}  // namespace equivbench

// Rollout videos: RGB frames encoded as VP9 in WebM with Debian's FFmpeg libraries (libavcodec,
// libavformat, libswscale). WebM because every browser plays it without patent-encumbered codecs.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "picture.h"

namespace equivbench {

// Writes `frames` (all of one size; odd sizes are cropped by a pixel) at `fps` to `path` (.webm),
// atomically: a half-written file never appears under that name.
Status write_webm(const std::string& path, const std::vector<RgbImage>& frames, int fps);

}  // namespace equivbench

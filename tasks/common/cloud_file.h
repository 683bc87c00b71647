// A point-cloud file is checked here before PCL reads it. PCL's readers trust what they are given:
// random bytes, a garbled header line or an ASCII body with stray bytes crash them (found by the fuzz
// target tests/fuzz/fuzz_cloud.cc), and a header promising 10^9 points makes them allocate and wait.
#pragma once

#include <string>

#include "equivbench/interfaces.h"

namespace equivbench {

// Accepts only a PCD file (v0.7, DATA ascii or binary) or a PLY file (ascii or binary, a vertex element
// with float x, y, z first) whose header is complete and consistent and whose body holds exactly what the
// header promises (ASCII: every point line has one number per field). Anything else is an error naming
// the file and the first problem found.
Status check_cloud_file(const std::string& path);

}  // namespace equivbench

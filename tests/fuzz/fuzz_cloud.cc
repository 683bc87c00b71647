// The point-cloud reader of `act` (PCD and PLY through PCL, behind our size check) on arbitrary bytes:
// a Status, never a crash, a hang or an allocation the file cannot back. The first byte picks the format.
#include "camera.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string path = equivbench::fuzz::input_file(data + 1, size - 1, data[0] % 2 ? ".ply" : ".pcd");
  std::vector<float> points;
  (void)equivbench::load_cloud(path, &points);
  return 0;
}

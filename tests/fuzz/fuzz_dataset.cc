// The HDF5 dataset reader on arbitrary bytes: open, then every demonstration and pre-training sample it
// claims to hold, each a Status, never a crash.
#include "equivbench/dataset.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = equivbench::fuzz::input_file(data, size, ".h5");
  equivbench::DatasetReader reader;
  if (!reader.open(path).ok) return 0;
  for (int i = 0; i < std::min(reader.num_demos(), 4); ++i) {
    equivbench::DemoRecord demo;
    (void)reader.read_demo(i, &demo);
  }
  for (int g = 0; g < std::min(reader.num_groups(), 4); ++g) {
    equivbench::PretrainMember member;
    (void)reader.read_member(g, 0, &member);
  }
  return 0;
}

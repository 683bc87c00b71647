// The study loader on arbitrary bytes: it must return a study or throw StudyError, never crash or hang.
#include "fuzz_input.h"
#include "study.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = equivbench::fuzz::input_file(data, size, ".yaml");
  try {
    equivbench::load_study(path, nullptr);
  } catch (const equivbench::StudyError&) {
  }
  return 0;
}

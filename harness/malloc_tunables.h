// Transparent huge pages for glibc's large allocations (GLIBC_TUNABLES glibc.malloc.hugetlb=1).
//
// glibc serves every allocation over 32 MB with its own mmap and unmaps it on free, so a training
// step's big tensors are page-faulted in afresh, 4 KB at a time, on every step: at the paper's
// sizes a VN pre-training step spent most of its time in the kernel zeroing pages. Backing those
// mappings with 2 MB pages makes the faults 512x rarer (bench/nn_bench.cc: a paper-size
// pre-training step 8.6 s -> 2.3 s, a PointNet step 5.9 s -> 1.0 s; docs/policies.md). glibc reads
// its tunables once at start-up, so they must be in a process's environment before it starts.
#pragma once

#include <cstdlib>
#include <string>

namespace equivbench {

constexpr const char* kHugePageMallocTunable = "glibc.malloc.hugetlb=1";

// GLIBC_TUNABLES with the huge-page tunable added (unchanged when it already sets hugetlb).
inline std::string glibc_tunables_with_huge_pages() {
  const char* current = std::getenv("GLIBC_TUNABLES");
  const std::string now = current ? current : "";
  if (now.find("glibc.malloc.hugetlb") != std::string::npos) return now;
  return now.empty() ? kHugePageMallocTunable : now + ":" + kHugePageMallocTunable;
}

}  // namespace equivbench

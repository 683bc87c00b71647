// Seeds and random streams (docs/design/tasks.md section 2.6): no global random state anywhere.
//
// episode seed = SplitMix64(FNV-1a-64("<study seed>/<task>/<kind>/<a>/<b>"))
// stream seed  = SplitMix64(episode seed XOR FNV-1a-64(stream name))
// generator    = std::mt19937_64 (its sequence is fixed by the C++ standard) with our own
//                conversions; std::*_distribution differs between standard libraries.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>

namespace equivbench {

inline uint64_t fnv1a64(std::string_view text) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// SplitMix64 finaliser.
inline uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline uint64_t stream_seed(uint64_t episode_seed, std::string_view stream) {
  return splitmix64(episode_seed ^ fnv1a64(stream));
}

// Episode seed of "<study seed>/<task>/<kind>/<a>/<b>", kind in {demo, pretrain, eval}.
inline uint64_t episode_seed(uint64_t study_seed, std::string_view task, std::string_view kind, std::string_view a,
                             std::string_view b) {
  std::string text = std::to_string(study_seed);
  for (std::string_view part : {task, kind, a, b}) {
    text += '/';
    text += part;
  }
  return splitmix64(fnv1a64(text));
}

// A named random stream with portable conversions.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  Rng(uint64_t episode_seed, std::string_view stream) : engine_(stream_seed(episode_seed, stream)) {}

  uint64_t next() { return engine_(); }
  // U[0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Integer in [0, n); multiply-shift on 64 bits avoids the modulo bias of small n well enough here.
  uint64_t below(uint64_t n) { return static_cast<uint64_t>((static_cast<unsigned __int128>(engine_()) * n) >> 64); }
  // Standard normal by Box-Muller (one draw per call; the pair's second value is discarded so
  // that the sequence does not depend on call parity).
  double normal() {
    double u1 = uniform();
    double u2 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace equivbench

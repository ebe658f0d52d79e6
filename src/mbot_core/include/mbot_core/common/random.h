// Random draws for the simulator, built only on the raw output of std::mt19937_64 (whose
// sequence the standard fixes), so a seed gives the same numbers with any standard library;
// std::normal_distribution and friends are implementation-defined and would not.
#pragma once

#include <cstdint>
#include <random>

namespace mbot::common {

// Uniform in [0, 1), 53 random bits.
double uniform01(std::mt19937_64& rng);

// Standard normal (Box-Muller; two uniforms per draw, nothing cached).
double gaussian(std::mt19937_64& rng);

// A well-mixed seed for sub-stream `stream` of `seed` (SplitMix64), so that each simulated
// sensor gets its own generator and e.g. changing the lidar's ray count leaves the robot's
// wheel slip sequence unchanged.
uint64_t deriveSeed(uint64_t seed, uint64_t stream);

}  // namespace mbot::common

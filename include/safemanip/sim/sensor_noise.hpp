#pragma once
/// @file
/// Bounded, reproducible sensor noise for the simulated sensors: per-frame seeds and the bounded
/// noise draw. Device parameters and noise models of the demonstrator's sensors come from
/// sensorPreset() (scene.hpp).

#include <array>
#include <cstdint>

#include "safemanip/core/random.hpp"
#include "safemanip/sim/scene.hpp"

namespace safemanip::sim {

/// The splitmix64 finaliser: a bijective 64-bit mix.
constexpr std::uint64_t mix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Seed of the noise generator of frame `sequence` of a sensor seeded with `seed`. Frames depend
/// on (seed, sequence) only, never on global state or on the order in which sensors run, so the
/// same scene, time and seed give bit-identical frames.
constexpr std::uint64_t frameSeed(std::uint64_t seed, std::uint64_t sequence) noexcept {
  return mix64(mix64(seed) ^ sequence);
}

/// Capture time of frame `sequence` of `sensor`: phase + sequence / rate [s].
inline double frameStamp(const SensorSpec& sensor, std::uint64_t sequence) noexcept {
  return sensor.phase + static_cast<double>(sequence) / sensor.rate;
}

/// One draw of the bounded noise of `noise` at range or depth z [m]: a zero-mean normal of
/// standard deviation noise.sigma(z) truncated at noise.truncation_k sigma (Rng::truncatedNormal),
/// so |result| <= noise.bound(z) always holds. Returns 0 without drawing if sigma(z) <= 0.
inline double boundedNoise(Rng& rng, const NoiseSpec& noise, double z) {
  const double sigma = noise.sigma(z);
  return sigma > 0.0 ? rng.truncatedNormal(sigma, noise.truncation_k) : 0.0;
}

/// Coefficients {constant [m], linear [1], quadratic [1/m]} of a polynomial c + l z + q z^2 that
/// bounds the simulated sensor's whole range error (bounded noise, laser range quantization,
/// Kinect disparity quantization, float rounding: the simulators' errorBound) at every range z in
/// [0, range_max]: the bound a consumer of the frames (the workspace monitor) configures for the
/// sensor. The noise part is taken as is; the rest is added to the constant (laser) or the
/// quadratic term (depth camera) with a 1 % margin.
/// @throws InvalidArgumentError for an invalid sensor (see the simulators' constructors).
std::array<double, 3> rangeErrorBoundPolynomial(const SensorSpec& sensor);

}  // namespace safemanip::sim

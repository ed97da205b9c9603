#pragma once
// Seeds and random numbers that do not depend on thread scheduling: every stream is derived from
// a run seed and the coordinates of the work it serves (sub-episode, repetition, member...).

#include <array>
#include <cstdint>
#include <initializer_list>
#include <limits>

namespace gs {

/// SplitMix64's finaliser: a bijective mix of 64 bits.
constexpr std::uint64_t mix_seed(std::uint64_t value) {
  value += 0x9e3779b97f4a7c15ULL;
  value = (value ^ (value >> 30)) * 0xbf58476d1ce4e5b9ULL;
  value = (value ^ (value >> 27)) * 0x94d049bb133111ebULL;
  return value ^ (value >> 31);
}

/// A seed for the stream at `coordinates` under `seed`.
constexpr std::uint64_t derive_seed(std::uint64_t seed, std::initializer_list<std::uint64_t> coordinates) {
  std::uint64_t s = mix_seed(seed);
  for (std::uint64_t c : coordinates) s = mix_seed(s ^ mix_seed(c + 0x632be59bd9b4e019ULL));
  return s;
}

/// Everything a Random holds: restoring it continues the stream exactly where it was saved
/// (checkpoints need that, and a reseed could not give it back).
struct RandomState {
  std::array<std::uint64_t, 4> words{};
  double spare_normal = 0.0;  ///< the second value of the last polar-method pair
  bool has_spare = false;     ///< whether normal() returns spare_normal next
  friend bool operator==(const RandomState&, const RandomState&) = default;
};

/// xoshiro256** (Blackman & Vigna): small, fast, and the same on every platform, unlike the
/// standard distributions whose output is implementation-defined.
class Random {
 public:
  explicit Random(std::uint64_t seed) { reseed(seed); }
  void reseed(std::uint64_t seed) {
    for (auto& word : state_) {
      seed = mix_seed(seed);
      word = seed;
    }
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  /// Standard normal (Marsaglia's polar method, deterministic given the stream).
  double normal();

  RandomState state() const { return {state_, spare_normal_, has_spare_}; }
  void set_state(const RandomState& state) {
    state_ = state.words;
    spare_normal_ = state.spare_normal;
    has_spare_ = state.has_spare;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> state_{};
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace gs

#pragma once
// Procedural textures: zero-mean, unit-variance multi-scale patterns precomputed once per type
// into a periodic tile, so shading a sample costs one bilinear lookup.

#include <string>
#include <vector>

namespace footfall::sim {

class TextureTile {
 public:
  static constexpr int kSize = 1024;           ///< texels per tile edge (power of two)
  static constexpr double kTexelsPerUnit = 16;  ///< one unit = the material's scale_m

  /// The shared tile of a texture type (concrete, carpet, brick, gravel, plain); built on first
  /// use, deterministic, thread-safe.
  static const TextureTile& get(const std::string& texture);

  /// Pattern value at texture coordinates in units of scale_m (bilinear, wraps around).
  float sample(double u_units, double v_units) const;

 private:
  /// Texels in 4 x 4 blocks of one 64-byte cache line each (blocks row-major over the tile),
  /// so that a bilinear fetch usually reads one line and neighbouring pixels, which walk the
  /// tile diagonally, share lines.
  std::vector<float> texels_;
  std::size_t offset_ = 0;  ///< first texel of texels_ on a 64-byte boundary
  std::size_t texelIndex(int x, int y) const {
    return offset_ + ((std::size_t(y >> 2) * (kSize >> 2) + std::size_t(x >> 2)) << 4) + std::size_t((y & 3) << 2) + std::size_t(x & 3);
  }
  friend TextureTile makeTile(const std::string& texture);
};

TextureTile makeTile(const std::string& texture);

}  // namespace footfall::sim

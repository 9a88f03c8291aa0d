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
  std::vector<float> texels_;
  friend TextureTile makeTile(const std::string& texture);
};

TextureTile makeTile(const std::string& texture);

}  // namespace footfall::sim

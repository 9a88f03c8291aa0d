#include "footfall/sim/texture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>

#include "footfall/core/error.hpp"

namespace footfall::sim {
namespace {

constexpr int N = TextureTile::kSize;

std::uint32_t hash2(std::uint32_t x, std::uint32_t y, std::uint32_t salt) {
  std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ salt * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

float hashUnit(std::uint32_t x, std::uint32_t y, std::uint32_t salt) { return static_cast<float>(hash2(x, y, salt) >> 8) / 16777216.0f; }

/// Periodic value noise with `cells` lattice cells across the tile, smoothstep-interpolated,
/// added with weight `amplitude` into `out`.
void addValueNoise(std::vector<float>& out, int cells, float amplitude, std::uint32_t salt) {
  const float scale = static_cast<float>(cells) / N;
  for (int y = 0; y < N; ++y) {
    const float fy = y * scale;
    const int iy = static_cast<int>(fy);
    float ty = fy - iy;
    ty = ty * ty * (3 - 2 * ty);
    const std::uint32_t y0 = static_cast<std::uint32_t>(iy % cells), y1 = static_cast<std::uint32_t>((iy + 1) % cells);
    for (int x = 0; x < N; ++x) {
      const float fx = x * scale;
      const int ix = static_cast<int>(fx);
      float tx = fx - ix;
      tx = tx * tx * (3 - 2 * tx);
      const std::uint32_t x0 = static_cast<std::uint32_t>(ix % cells), x1 = static_cast<std::uint32_t>((ix + 1) % cells);
      const float a = hashUnit(x0, y0, salt), b = hashUnit(x1, y0, salt), c = hashUnit(x0, y1, salt), d = hashUnit(x1, y1, salt);
      const float v = (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
      out[static_cast<std::size_t>(y) * N + x] += amplitude * (2 * v - 1);
    }
  }
}

/// Periodic cellular pattern: each texel takes the random shade of its nearest feature point,
/// darkened near cell borders (stones with dark joints).
void addCells(std::vector<float>& out, int cells, float amplitude, std::uint32_t salt) {
  const float cell = static_cast<float>(N) / cells;
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) {
      const int cx = static_cast<int>(x / cell), cy = static_cast<int>(y / cell);
      float d1 = 1e9f, d2 = 1e9f, shade = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int gx = cx + dx, gy = cy + dy;
          const std::uint32_t wx = static_cast<std::uint32_t>((gx + cells) % cells), wy = static_cast<std::uint32_t>((gy + cells) % cells);
          const float px = (gx + 0.15f + 0.7f * hashUnit(wx, wy, salt)) * cell;
          const float py = (gy + 0.15f + 0.7f * hashUnit(wx, wy, salt + 1)) * cell;
          const float d = std::hypot(px - x, py - y);
          if (d < d1) {
            d2 = d1;
            d1 = d;
            shade = hashUnit(wx, wy, salt + 2);
          } else if (d < d2) {
            d2 = d;
          }
        }
      const float border = std::clamp((d2 - d1) / (0.15f * cell), 0.0f, 1.0f);
      out[static_cast<std::size_t>(y) * N + x] += amplitude * ((2 * shade - 1) * border - (1 - border) * 1.5f);
    }
}

void addBricks(std::vector<float>& out, float amplitude, std::uint32_t salt) {
  // Bricks 4 x 2 units with 0.25-unit mortar joints, alternate courses offset by half a brick.
  const float tpu = static_cast<float>(TextureTile::kTexelsPerUnit);
  const float bw = 4 * tpu, bh = 2 * tpu, mortar = 0.25f * tpu;
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) {
      const int row = static_cast<int>(y / bh);
      const float xs = x + (row % 2 ? bw / 2 : 0);
      const int col = static_cast<int>(xs / bw) % static_cast<int>(N / bw);
      const float lx = std::fmod(xs, bw), ly = std::fmod(static_cast<float>(y), bh);
      const bool joint = lx < mortar || ly < mortar;
      const float shade = 2 * hashUnit(static_cast<std::uint32_t>(col), static_cast<std::uint32_t>(row), salt) - 1;
      out[static_cast<std::size_t>(y) * N + x] += amplitude * (joint ? -1.8f : 0.6f * shade);
    }
}

void normalize(std::vector<float>& t) {
  double mean = 0, sq = 0;
  for (float v : t) mean += v;
  mean /= static_cast<double>(t.size());
  for (float v : t) sq += (v - mean) * (v - mean);
  const double sd = std::sqrt(sq / static_cast<double>(t.size()));
  const float inv = sd > 1e-9 ? static_cast<float>(1.0 / sd) : 0.0f;
  for (float& v : t) v = std::clamp(static_cast<float>((v - mean) * inv), -3.0f, 3.0f);
}

}  // namespace

TextureTile makeTile(const std::string& texture) {
  TextureTile tile;
  std::vector<float> t(static_cast<std::size_t>(N) * N, 0.0f);
  const int units = static_cast<int>(N / TextureTile::kTexelsPerUnit);  // 64 units per tile
  if (texture == "concrete") {
    // Aggregate-like fBm from 4 units down to 1/8 unit, plus small dark pores.
    addValueNoise(t, units / 4, 1.0f, 11);
    addValueNoise(t, units / 2, 0.7f, 12);
    addValueNoise(t, units, 0.55f, 13);
    addValueNoise(t, units * 2, 0.45f, 14);
    addValueNoise(t, units * 4, 0.4f, 15);
    addValueNoise(t, units * 8, 0.3f, 16);
    std::vector<float> pores(t.size(), 0.0f);
    addValueNoise(pores, units * 3, 1.0f, 17);
    for (std::size_t i = 0; i < t.size(); ++i)
      if (pores[i] > 0.72f) t[i] -= 2.5f * (pores[i] - 0.72f) / 0.28f;
  } else if (texture == "carpet") {
    // Dominated by fine fibres, with faint mottling.
    addValueNoise(t, units * 8, 1.0f, 21);
    addValueNoise(t, units * 4, 0.6f, 22);
    addValueNoise(t, units / 2, 0.35f, 23);
  } else if (texture == "brick") {
    addBricks(t, 1.0f, 31);
    addValueNoise(t, units * 4, 0.35f, 32);
    addValueNoise(t, units, 0.25f, 33);
  } else if (texture == "gravel") {
    addCells(t, units, 1.0f, 41);
    addValueNoise(t, units * 8, 0.35f, 42);
  } else if (texture == "plain") {
    return tile;  // no texels: sample() gives 0
  } else {
    fail(ErrorCategory::Input, "unknown texture '{}'", texture);
  }
  normalize(t);
  // Row-major while generating, blocked for sampling.
  std::vector<float> blocked(t.size() + 16);
  const std::size_t misalign = (reinterpret_cast<std::uintptr_t>(blocked.data()) / sizeof(float)) % 16;
  tile.offset_ = misalign ? 16 - misalign : 0;
  tile.texels_ = std::move(blocked);
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) tile.texels_[tile.texelIndex(x, y)] = t[static_cast<std::size_t>(y) * N + x];
  return tile;
}

const TextureTile& TextureTile::get(const std::string& texture) {
  static std::mutex mutex;
  static std::map<std::string, TextureTile> tiles;
  std::lock_guard lock(mutex);
  auto it = tiles.find(texture);
  if (it == tiles.end()) it = tiles.emplace(texture, makeTile(texture)).first;
  return it->second;
}

float TextureTile::sample(double u_units, double v_units) const {
  if (texels_.empty()) return 0.0f;
  const double fu = u_units * kTexelsPerUnit, fv = v_units * kTexelsPerUnit;
  const double flu = std::floor(fu), flv = std::floor(fv);
  const float tu = static_cast<float>(fu - flu), tv = static_cast<float>(fv - flv);
  const auto iu = static_cast<std::int64_t>(flu), iv = static_cast<std::int64_t>(flv);
  const int x0 = static_cast<int>(iu & (N - 1)), y0 = static_cast<int>(iv & (N - 1));
  const int x1 = (x0 + 1) & (N - 1), y1 = (y0 + 1) & (N - 1);
  const float a = texels_[texelIndex(x0, y0)], b = texels_[texelIndex(x1, y0)];
  const float c = texels_[texelIndex(x0, y1)], d = texels_[texelIndex(x1, y1)];
  const float top = a + (b - a) * tu, bottom = c + (d - c) * tu;
  return top + (bottom - top) * tv;
}

}  // namespace footfall::sim

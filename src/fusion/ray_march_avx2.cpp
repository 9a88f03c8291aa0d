#include "ray_march.hpp"

#if FOOTFALL_FUSION_AVX2

#include <immintrin.h>

#include <cmath>
#include <cstddef>

#include "avx2_lanes.hpp"

// Compiled for AVX2 without FMA, as the voxel kernels (voxel_row_avx2.cpp): the lanes must round
// where the scalar march in raycast.cpp rounds. Each early return of the scalar step becomes a
// lane mask here; the comments name the scalar step's cases.

namespace footfall::fusion::detail {

static_assert(sizeof(Voxel) == 8 && offsetof(Voxel, weight_q) == 4 && offsetof(Voxel, observations) == 6,
              "the gathers read a voxel as its SDF and one 32-bit gate word");

namespace {

#define FF_AVX2 __attribute__((target("avx2")))

FF_AVX2 inline __m256 asMask(__m256i m) { return _mm256_castsi256_ps(m); }
FF_AVX2 inline __m256i asInt(__m256 m) { return _mm256_castps_si256(m); }
FF_AVX2 inline __m256 andNot(__m256 a, __m256 not_b) { return _mm256_andnot_ps(not_b, a); }  ///< a & !b
FF_AVX2 inline __m256 select(__m256 mask, __m256 if_true, __m256 if_false) { return _mm256_blendv_ps(if_false, if_true, mask); }

/// floorToInt per lane: truncation, minus one where that rounded up.
FF_AVX2 inline __m256i floorInt(__m256 x) {
  const __m256i i = _mm256_cvttps_epi32(x);
  const __m256 up = _mm256_cmp_ps(x, _mm256_cvtepi32_ps(i), _CMP_LT_OQ);
  return _mm256_add_epi32(i, asInt(up));  // the mask is -1 where true
}

/// 0 <= i < n per lane.
FF_AVX2 inline __m256 inRange(__m256i i, int n) {
  return asMask(_mm256_and_si256(_mm256_cmpgt_epi32(i, _mm256_set1_epi32(-1)), _mm256_cmpgt_epi32(_mm256_set1_epi32(n), i)));
}

/// (b + ring) mod n for 0 <= b < n.
FF_AVX2 inline __m256i wrap(__m256i b, int ring, int n) {
  const __m256i s = _mm256_add_epi32(b, _mm256_set1_epi32(ring));
  return _mm256_sub_epi32(s, _mm256_and_si256(_mm256_cmpgt_epi32(s, _mm256_set1_epi32(n - 1)), _mm256_set1_epi32(n)));
}

/// std::max(a, b) of the scalar code: a < b ? b : a.
FF_AVX2 inline __m256 maxOf(__m256 a, __m256 b) { return select(_mm256_cmp_ps(a, b, _CMP_LT_OQ), b, a); }

struct Consts {
  const MarchVolume& v;
  __m256 vs, inv_vs, quarter_vs, two_vs, half_vs, tri_band, unknown_step, min_q, super_len, block_len;
  __m256 ox, oy, oz;
  __m256i min_obs;
  int x_stride_y, x_stride_z;  ///< voxel index per storage block step along y, z (* 512)

  FF_AVX2 explicit Consts(const MarchVolume& vol)
      : v(vol),
        vs(_mm256_set1_ps(vol.vs)),
        inv_vs(_mm256_set1_ps(vol.inv_vs)),
        quarter_vs(_mm256_set1_ps(0.25f * vol.vs)),
        two_vs(_mm256_set1_ps(2 * vol.vs)),
        half_vs(_mm256_set1_ps(0.5f * vol.vs)),
        tri_band(_mm256_set1_ps(2.5f * vol.vs)),
        unknown_step(_mm256_set1_ps(vol.unknown_step)),
        min_q(_mm256_set1_ps(vol.min_q)),
        super_len(_mm256_set1_ps(TsdfVolume::kSuper * TsdfVolume::kBlock * vol.vs)),
        block_len(_mm256_set1_ps(TsdfVolume::kBlock * vol.vs)),
        ox(_mm256_set1_ps(vol.o_x)),
        oy(_mm256_set1_ps(vol.o_y)),
        oz(_mm256_set1_ps(vol.o_z)),
        min_obs(_mm256_set1_epi32(vol.min_obs)),
        x_stride_y(vol.blocks_x * TsdfVolume::kBlockVoxels),
        x_stride_z(vol.blocks_x * vol.blocks_y * TsdfVolume::kBlockVoxels) {}

  /// TsdfVolume::usable of gathered gate words (weight_q low half, observations high half).
  FF_AVX2 __m256 usable(__m256i gate) const {
    const __m256i w = _mm256_and_si256(gate, _mm256_set1_epi32(0xFFFF));
    const __m256i obs = _mm256_srli_epi32(gate, 16);
    const __m256 w_pos = asMask(_mm256_cmpgt_epi32(w, _mm256_setzero_si256()));
    const __m256 w_ok = _mm256_cmp_ps(_mm256_cvtepi32_ps(w), min_q, _CMP_GE_OQ);
    const __m256 obs_ok = asMask(_mm256_cmpgt_epi32(obs, _mm256_sub_epi32(min_obs, _mm256_set1_epi32(1))));
    return _mm256_and_ps(_mm256_and_ps(w_pos, w_ok), obs_ok);
  }

  /// Voxel index parts per axis (TsdfVolume::AxisAddressing) of window-relative voxel coordinates.
  FF_AVX2 __m256i partX(__m256i x) const {
    return _mm256_add_epi32(_mm256_slli_epi32(wrap(_mm256_srai_epi32(x, 3), v.ring_x, v.blocks_x), 9), _mm256_and_si256(x, _mm256_set1_epi32(7)));
  }
  FF_AVX2 __m256i partY(__m256i y) const {
    return _mm256_add_epi32(_mm256_mullo_epi32(wrap(_mm256_srai_epi32(y, 3), v.ring_y, v.blocks_y), _mm256_set1_epi32(x_stride_y)),
                            _mm256_slli_epi32(_mm256_and_si256(y, _mm256_set1_epi32(7)), 3));
  }
  FF_AVX2 __m256i partZ(__m256i z) const {
    return _mm256_add_epi32(_mm256_mullo_epi32(wrap(_mm256_srai_epi32(z, 3), v.ring_z, v.blocks_z), _mm256_set1_epi32(x_stride_z)),
                            _mm256_slli_epi32(_mm256_and_si256(z, _mm256_set1_epi32(7)), 6));
  }

  /// Gathers the SDF and the gate of voxels `index` in the lanes of `mask` (others: 0): each
  /// voxel as one 64-bit element, four per gather, split into its two words afterwards.
  FF_AVX2 void gatherVoxel(__m256i index, __m256 mask, __m256& sdf, __m256i& gate) const {
    const double* base = reinterpret_cast<const double*>(v.voxels);
    const __m256i m = asInt(mask);
    const __m256d m_lo = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(m)));
    const __m256d m_hi = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_extracti128_si256(m, 1)));
    const __m256 lo = _mm256_castpd_ps(_mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, _mm256_castsi256_si128(index), m_lo, sizeof(Voxel)));
    const __m256 hi = _mm256_castpd_ps(_mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, _mm256_extracti128_si256(index, 1), m_hi, sizeof(Voxel)));
    sdf = evenLanes(lo, hi);
    gate = asInt(oddLanes(lo, hi));
  }

  /// cellExit of raycast.cpp: where o + t d leaves cell c of size `size` (axes with infinite
  /// inv_d ignored).
  FF_AVX2 __m256 cellExit(__m256i cx, __m256i cy, __m256i cz, __m256 size, __m256 idx, __m256 idy, __m256 idz) const {
    const __m256 inf = _mm256_set1_ps(INFINITY);
    auto axis = [&](__m256i c, __m256 inv_d, __m256 o) FF_AVX2 {
      const __m256 positive = _mm256_cmp_ps(inv_d, _mm256_setzero_ps(), _CMP_GT_OQ);
      const __m256i cell = _mm256_add_epi32(c, _mm256_and_si256(asInt(positive), _mm256_set1_epi32(1)));
      const __m256 bound = _mm256_mul_ps(_mm256_cvtepi32_ps(cell), size);
      const __m256 t = _mm256_mul_ps(_mm256_sub_ps(bound, o), inv_d);
      return select(_mm256_cmp_ps(inv_d, inf, _CMP_NEQ_OQ), t, inf);
    };
    // std::min(t, a): a < t ? a : t; exact either way for these finite or infinite values.
    const __m256 tx = axis(cx, idx, ox), ty = axis(cy, idy, oy), tz = axis(cz, idz, oz);
    __m256 t = select(_mm256_cmp_ps(tx, inf, _CMP_LT_OQ), tx, inf);
    t = select(_mm256_cmp_ps(ty, t, _CMP_LT_OQ), ty, t);
    return select(_mm256_cmp_ps(tz, t, _CMP_LT_OQ), tz, t);
  }
};

/// Trilinear blend of corners c[k] (k = x + 2 y + 4 z), as MarchGrid::blend.
FF_AVX2 inline __m256 blend(const __m256* c, __m256 tx, __m256 ty, __m256 tz) {
  const __m256 x00 = _mm256_add_ps(c[0], _mm256_mul_ps(tx, _mm256_sub_ps(c[1], c[0])));
  const __m256 x10 = _mm256_add_ps(c[2], _mm256_mul_ps(tx, _mm256_sub_ps(c[3], c[2])));
  const __m256 x01 = _mm256_add_ps(c[4], _mm256_mul_ps(tx, _mm256_sub_ps(c[5], c[4])));
  const __m256 x11 = _mm256_add_ps(c[6], _mm256_mul_ps(tx, _mm256_sub_ps(c[7], c[6])));
  const __m256 y0 = _mm256_add_ps(x00, _mm256_mul_ps(ty, _mm256_sub_ps(x10, x00)));
  const __m256 y1 = _mm256_add_ps(x01, _mm256_mul_ps(ty, _mm256_sub_ps(x11, x01)));
  return _mm256_add_ps(y0, _mm256_mul_ps(tz, _mm256_sub_ps(y1, y0)));
}

}  // namespace

FF_AVX2 unsigned marchLanesAvx2(const MarchVolume& vol, MarchLanes& L, int max_steps, unsigned& crossings) {
  const Consts k(vol);
  const __m256 lane_live = asMask(_mm256_load_si256(reinterpret_cast<const __m256i*>(L.live)));
  const __m256 t0 = _mm256_load_ps(L.t0), t1 = _mm256_load_ps(L.t1);
  const __m256 dx = _mm256_load_ps(L.dx), dy = _mm256_load_ps(L.dy), dz = _mm256_load_ps(L.dz);
  const __m256 idx = _mm256_load_ps(L.inv_dx), idy = _mm256_load_ps(L.inv_dy), idz = _mm256_load_ps(L.inv_dz);
  __m256 t = _mm256_load_ps(L.t), prev_t = _mm256_load_ps(L.prev_t), prev_sdf = _mm256_load_ps(L.prev_sdf);
  __m256 nsu = _mm256_load_ps(L.no_skip_until);
  __m256 prev_valid = asMask(_mm256_load_si256(reinterpret_cast<const __m256i*>(L.prev_valid)));
  __m256 prev_tri = asMask(_mm256_load_si256(reinterpret_cast<const __m256i*>(L.prev_tri)));
  __m256 after_free = asMask(_mm256_load_si256(reinterpret_cast<const __m256i*>(L.after_free)));
  __m256 hit_sdf = _mm256_setzero_ps();
  const __m256 all = asMask(_mm256_set1_epi32(-1));
  unsigned finished = 0;
  crossings = 0;

  for (int s = 0; s < max_steps && finished == 0; ++s) {
    const __m256 live = _mm256_and_ps(lane_live, _mm256_cmp_ps(t, t1, _CMP_LE_OQ));
    const __m256 ended = andNot(lane_live, live);  // t passed t1: no surface
    const __m256 px = _mm256_add_ps(k.ox, _mm256_mul_ps(t, dx));
    const __m256 py = _mm256_add_ps(k.oy, _mm256_mul_ps(t, dy));
    const __m256 pz = _mm256_add_ps(k.oz, _mm256_mul_ps(t, dz));
    const __m256i gx = floorInt(_mm256_mul_ps(px, k.inv_vs)), gy = floorInt(_mm256_mul_ps(py, k.inv_vs)),
                  gz = floorInt(_mm256_mul_ps(pz, k.inv_vs));
    const __m256 inside = _mm256_and_ps(live, _mm256_and_ps(_mm256_and_ps(inRange(gx, vol.nvx), inRange(gy, vol.nvy)), inRange(gz, vol.nvz)));
    const __m256 outside = andNot(live, inside);  // case: outside the window

    // Superblock summary.
    const __m256i bx = _mm256_srai_epi32(gx, 3), by = _mm256_srai_epi32(gy, 3), bz = _mm256_srai_epi32(gz, 3);
    const __m256i sx = _mm256_srai_epi32(bx, 2), sy = _mm256_srai_epi32(by, 2), sz = _mm256_srai_epi32(bz, 2);
    const __m256i super_index = _mm256_add_epi32(
        _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(sz, _mm256_set1_epi32(vol.supers_y)), sy), _mm256_set1_epi32(vol.supers_x)), sx);
    const __m256i super = _mm256_and_si256(
        _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(vol.super_state), super_index, asInt(inside), 1),
        _mm256_set1_epi32(0xFF));
    const __m256 super_free = asMask(_mm256_cmpeq_epi32(super, _mm256_set1_epi32(TsdfVolume::kSuperFree)));
    const __m256 super_empty = asMask(_mm256_cmpeq_epi32(super, _mm256_set1_epi32(TsdfVolume::kSuperEmpty)));
    const __m256 past_nsu = _mm256_cmp_ps(t, nsu, _CMP_GE_OQ);
    const __m256 skip_super = _mm256_and_ps(inside, _mm256_or_ps(super_empty, _mm256_and_ps(super_free, past_nsu)));
    __m256 rest = andNot(inside, skip_super);

    // Block summary.
    const __m256i block = _mm256_add_epi32(
        _mm256_mullo_epi32(_mm256_add_epi32(_mm256_mullo_epi32(wrap(bz, vol.ring_z, vol.blocks_z), _mm256_set1_epi32(vol.blocks_y)),
                                            wrap(by, vol.ring_y, vol.blocks_y)),
                           _mm256_set1_epi32(vol.blocks_x)),
        wrap(bx, vol.ring_x, vol.blocks_x));
    const __m256 block_min = _mm256_mask_i32gather_ps(_mm256_setzero_ps(), vol.block_min_sdf, block, rest, 4);
    const __m256 block_finite = _mm256_cmp_ps(block_min, _mm256_set1_ps(INFINITY), _CMP_NEQ_OQ);
    const __m256 skip_block = _mm256_and_ps(_mm256_and_ps(rest, _mm256_cmp_ps(block_min, _mm256_setzero_ps(), _CMP_GT_OQ)),
                                            _mm256_or_ps(andNot(all, block_finite), past_nsu));
    rest = andNot(rest, skip_block);

    // Back-up after free space.
    const __m256 back_up = _mm256_and_ps(rest, after_free);
    rest = andNot(rest, after_free);

    // The voxel itself.
    const __m256i voxel = _mm256_add_epi32(
        _mm256_add_epi32(_mm256_slli_epi32(block, 9), _mm256_slli_epi32(_mm256_and_si256(gz, _mm256_set1_epi32(7)), 6)),
        _mm256_add_epi32(_mm256_slli_epi32(_mm256_and_si256(gy, _mm256_set1_epi32(7)), 3), _mm256_and_si256(gx, _mm256_set1_epi32(7))));
    __m256 sdf;
    __m256i gate;
    k.gatherVoxel(voxel, rest, sdf, gate);
    const __m256 usable = k.usable(gate);
    const __m256 unusable = andNot(rest, usable);
    rest = _mm256_and_ps(rest, usable);

    // Trilinear sample near the surface.
    __m256 tri = _mm256_setzero_ps();
    const __m256 abs_sdf = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), sdf);
    const __m256 near = _mm256_and_ps(rest, _mm256_cmp_ps(abs_sdf, k.tri_band, _CMP_LT_OQ));
    if (_mm256_movemask_ps(near) != 0) {
      const __m256 half = _mm256_set1_ps(0.5f);
      const __m256 fx = _mm256_sub_ps(_mm256_mul_ps(px, k.inv_vs), half), fy = _mm256_sub_ps(_mm256_mul_ps(py, k.inv_vs), half),
                   fz = _mm256_sub_ps(_mm256_mul_ps(pz, k.inv_vs), half);
      const __m256i ix = floorInt(fx), iy = floorInt(fy), iz = floorInt(fz);
      const __m256i one = _mm256_set1_epi32(1);
      const __m256i ix1 = _mm256_add_epi32(ix, one), iy1 = _mm256_add_epi32(iy, one), iz1 = _mm256_add_epi32(iz, one);
      const __m256 in_grid = _mm256_and_ps(
          _mm256_and_ps(_mm256_and_ps(inRange(ix, vol.nvx), inRange(ix1, vol.nvx)), _mm256_and_ps(inRange(iy, vol.nvy), inRange(iy1, vol.nvy))),
          _mm256_and_ps(inRange(iz, vol.nvz), inRange(iz1, vol.nvz)));
      __m256 ok = _mm256_and_ps(near, in_grid);
      if (_mm256_movemask_ps(ok) != 0) {
        const __m256i x[2] = {k.partX(ix), k.partX(ix1)}, y[2] = {k.partY(iy), k.partY(iy1)}, z[2] = {k.partZ(iz), k.partZ(iz1)};
        __m256 c[8];
        const __m256 gather_mask = ok;
        for (int i = 0; i < 8; ++i) {
          __m256i g;
          k.gatherVoxel(_mm256_add_epi32(_mm256_add_epi32(x[i & 1], y[(i >> 1) & 1]), z[i >> 2]), gather_mask, c[i], g);
          ok = _mm256_and_ps(ok, k.usable(g));
        }
        const __m256 value = blend(c, _mm256_sub_ps(fx, _mm256_cvtepi32_ps(ix)), _mm256_sub_ps(fy, _mm256_cvtepi32_ps(iy)),
                                   _mm256_sub_ps(fz, _mm256_cvtepi32_ps(iz)));
        sdf = select(ok, value, sdf);
        tri = ok;
      }
    }

    // A + to - crossing ends the lane; otherwise the step goes on from this sample.
    const __m256 crossing = _mm256_and_ps(_mm256_and_ps(rest, prev_valid),
                                          _mm256_and_ps(_mm256_cmp_ps(prev_sdf, _mm256_setzero_ps(), _CMP_GT_OQ),
                                                        _mm256_cmp_ps(sdf, _mm256_setzero_ps(), _CMP_LE_OQ)));
    const __m256 advance = andNot(rest, crossing);

    // New t per case.
    const __m256 t_super = _mm256_add_ps(maxOf(t, k.cellExit(sx, sy, sz, k.super_len, idx, idy, idz)), k.quarter_vs);
    const __m256 t_block = _mm256_add_ps(maxOf(t, k.cellExit(bx, by, bz, k.block_len, idx, idy, idz)), k.quarter_vs);
    const __m256 t_back = maxOf(t0, _mm256_sub_ps(t, k.two_vs));
    const __m256 sdf_step = select(_mm256_cmp_ps(sdf, _mm256_setzero_ps(), _CMP_GT_OQ), maxOf(k.half_vs, _mm256_mul_ps(_mm256_set1_ps(0.8f), sdf)), k.half_vs);
    const __m256 t_unknown = _mm256_add_ps(t, k.unknown_step);
    __m256 t_new = t;
    t_new = select(_mm256_or_ps(outside, unusable), t_unknown, t_new);
    t_new = select(skip_super, t_super, t_new);
    t_new = select(skip_block, t_block, t_new);
    t_new = select(back_up, t_back, t_new);
    t_new = select(advance, _mm256_add_ps(t, sdf_step), t_new);

    nsu = select(back_up, _mm256_add_ps(t, k.vs), nsu);
    after_free = select(skip_super, _mm256_or_ps(after_free, super_free), after_free);
    after_free = select(skip_block, _mm256_or_ps(after_free, block_finite), after_free);
    after_free = andNot(after_free, back_up);
    const __m256 invalidate = _mm256_or_ps(_mm256_or_ps(outside, unusable), _mm256_or_ps(skip_super, skip_block));
    prev_valid = _mm256_or_ps(andNot(prev_valid, invalidate), advance);
    prev_tri = select(advance, tri, prev_tri);
    prev_sdf = select(advance, sdf, prev_sdf);
    prev_t = select(advance, t, prev_t);
    hit_sdf = select(crossing, sdf, hit_sdf);
    t = t_new;

    crossings = static_cast<unsigned>(_mm256_movemask_ps(crossing));
    finished = crossings | static_cast<unsigned>(_mm256_movemask_ps(ended));
  }

  _mm256_store_ps(L.t, t);
  _mm256_store_ps(L.prev_t, prev_t);
  _mm256_store_ps(L.prev_sdf, prev_sdf);
  _mm256_store_ps(L.no_skip_until, nsu);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.prev_valid), asInt(prev_valid));
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.prev_tri), asInt(prev_tri));
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.after_free), asInt(after_free));
  _mm256_store_ps(L.hit_sdf, hit_sdf);
  return finished;
}

FF_AVX2 unsigned gradientsAvx2(const MarchVolume& vol, const float* px, const float* py, const float* pz, unsigned lanes, float* grad_x,
                               float* grad_y, float* grad_z) {
  const Consts k(vol);
  const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  const __m256 wanted = asMask(_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(int(lanes)), lane_bit), lane_bit));
  const __m256 half = _mm256_set1_ps(0.5f);
  const __m256 fx = _mm256_sub_ps(_mm256_mul_ps(_mm256_loadu_ps(px), k.inv_vs), half);
  const __m256 fy = _mm256_sub_ps(_mm256_mul_ps(_mm256_loadu_ps(py), k.inv_vs), half);
  const __m256 fz = _mm256_sub_ps(_mm256_mul_ps(_mm256_loadu_ps(pz), k.inv_vs), half);
  const __m256i ix = floorInt(fx), iy = floorInt(fy), iz = floorInt(fz);
  const __m256i one = _mm256_set1_epi32(1), two = _mm256_set1_epi32(2);
  // MarchGrid::gradient's bounds: ix - 1 and ix + 2 inside the window on every axis.
  __m256 ok = _mm256_and_ps(wanted, _mm256_and_ps(_mm256_and_ps(inRange(_mm256_sub_epi32(ix, one), vol.nvx), inRange(_mm256_add_epi32(ix, two), vol.nvx)),
                                                  _mm256_and_ps(inRange(_mm256_sub_epi32(iy, one), vol.nvy), inRange(_mm256_add_epi32(iy, two), vol.nvy))));
  ok = _mm256_and_ps(ok, _mm256_and_ps(inRange(_mm256_sub_epi32(iz, one), vol.nvz), inRange(_mm256_add_epi32(iz, two), vol.nvz)));
  if (_mm256_movemask_ps(ok) == 0) return 0;
  __m256i x[4], y[4], z[4];
  for (int i = 0; i < 4; ++i) {
    const __m256i d = _mm256_set1_epi32(i - 1);
    x[i] = k.partX(_mm256_add_epi32(ix, d)), y[i] = k.partY(_mm256_add_epi32(iy, d)), z[i] = k.partZ(_mm256_add_epi32(iz, d));
  }
  // f[l][j][i]: voxel (ix - 1 + i, iy - 1 + j, iz - 1 + l); the core 2 x 2 x 2 and three arms.
  __m256 f[4][4][4];
  const __m256 gather_mask = ok;
  auto take = [&](int i, int j, int l) FF_AVX2 {
    __m256i gate;
    k.gatherVoxel(_mm256_add_epi32(_mm256_add_epi32(x[i], y[j]), z[l]), gather_mask, f[l][j][i], gate);
    ok = _mm256_and_ps(ok, k.usable(gate));
  };
  for (int a = 1; a <= 2; ++a)
    for (int b = 1; b <= 2; ++b) {
      for (int i = 0; i < 4; ++i) take(i, a, b);
      take(a, 0, b), take(a, 3, b), take(a, b, 0), take(a, b, 3);
    }
  __m256 dx[8], dy[8], dz[8];
  for (int c = 0; c < 8; ++c) {
    const int i = 1 + (c & 1), j = 1 + ((c >> 1) & 1), l = 1 + (c >> 2);
    dx[c] = _mm256_sub_ps(f[l][j][i + 1], f[l][j][i - 1]);
    dy[c] = _mm256_sub_ps(f[l][j + 1][i], f[l][j - 1][i]);
    dz[c] = _mm256_sub_ps(f[l + 1][j][i], f[l - 1][j][i]);
  }
  const __m256 tx = _mm256_sub_ps(fx, _mm256_cvtepi32_ps(ix)), ty = _mm256_sub_ps(fy, _mm256_cvtepi32_ps(iy)),
               tz = _mm256_sub_ps(fz, _mm256_cvtepi32_ps(iz));
  _mm256_storeu_ps(grad_x, blend(dx, tx, ty, tz));
  _mm256_storeu_ps(grad_y, blend(dy, tx, ty, tz));
  _mm256_storeu_ps(grad_z, blend(dz, tx, ty, tz));
  return static_cast<unsigned>(_mm256_movemask_ps(ok));
}

#undef FF_AVX2

}  // namespace footfall::fusion::detail

#endif

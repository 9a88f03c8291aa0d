#include "voxel_row.hpp"

#if FOOTFALL_FUSION_AVX2

#include <immintrin.h>

#include <cmath>

#include "avx2_lanes.hpp"

// The project builds for baseline x86-64; only these functions are compiled for AVX2 (without
// FMA: a fused multiply-add rounds once where the portable loop rounds twice, and the two paths
// must agree bit for bit).

namespace footfall::fusion::detail {

bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

namespace {

__attribute__((target("avx2"))) inline __m256 maskOf(__m256i m) { return _mm256_castsi256_ps(m); }

__attribute__((target("avx2"))) inline bool none(__m256 m) { return _mm256_movemask_ps(m) == 0; }

/// The first half of a row's update: projection and the gathers of depth and sigma. Split from
/// the rest so that two rows' gathers are in flight together (their latency is what a row costs).
struct RowFront {
  __m256 Z, XN, YN, U, V, live, d0, sigma;
  __m256i pixel;
};

__attribute__((target("avx2"))) inline RowFront rowFront(const RowUpdateParams& prm, const Eigen::Vector3f& start, const Eigen::Vector3f& step) {
  // Projection, as the portable loop does it (division, not a reciprocal estimate).
  // Camera coordinates start + k step by the portable loop's running sum: lane k takes k
  // additions of the step, one lane more per round (adding 0 leaves a lane exact). Built in
  // registers: loading a vector just stored by scalar code would stall store forwarding.
  __m256 X = _mm256_set1_ps(start.x()), Y = _mm256_set1_ps(start.y()), Z = _mm256_set1_ps(start.z());
  {
    const __m256 sx = _mm256_set1_ps(step.x()), sy = _mm256_set1_ps(step.y()), sz = _mm256_set1_ps(step.z());
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    for (int k = 0; k < 7; ++k) {
      const __m256 on = maskOf(_mm256_cmpgt_epi32(lane, _mm256_set1_epi32(k)));
      X = _mm256_add_ps(X, _mm256_and_ps(sx, on));
      Y = _mm256_add_ps(Y, _mm256_and_ps(sy, on));
      Z = _mm256_add_ps(Z, _mm256_and_ps(sz, on));
    }
  }
  const __m256 iz = _mm256_div_ps(_mm256_set1_ps(1.0f), Z);
  const __m256 XN = _mm256_mul_ps(X, iz), YN = _mm256_mul_ps(Y, iz);
  const __m256 U = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(prm.fx), XN), _mm256_set1_ps(prm.cx));
  const __m256 V = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(prm.fy), YN), _mm256_set1_ps(prm.cy));
  const __m256 u_hi = _mm256_set1_ps(prm.u_hi), v_hi = _mm256_set1_ps(prm.v_hi), minus_half = _mm256_set1_ps(-0.5f);
  const __m256 live0 = _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(Z, _mm256_set1_ps(prm.min_depth), _CMP_GE_OQ), _mm256_cmp_ps(U, minus_half, _CMP_GT_OQ)),
                              _mm256_and_ps(_mm256_cmp_ps(V, minus_half, _CMP_GT_OQ),
                                            _mm256_and_ps(_mm256_cmp_ps(U, u_hi, _CMP_LT_OQ), _mm256_cmp_ps(V, v_hi, _CMP_LT_OQ))));
  // Nearest pixel (u, v > -0.5 on the live lanes, so truncating u + 0.5 rounds).
  const __m256 half = _mm256_set1_ps(0.5f);
  const __m256i nu = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_min_ps(_mm256_max_ps(U, _mm256_setzero_ps()), u_hi), half));
  const __m256i nv = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_min_ps(_mm256_max_ps(V, _mm256_setzero_ps()), v_hi), half));
  const __m256i pixel = _mm256_and_si256(_mm256_castps_si256(live0), _mm256_add_epi32(_mm256_mullo_epi32(nv, _mm256_set1_epi32(prm.width)), nu));
  const __m256 zero = _mm256_setzero_ps();
  // Depth and sigma from dense arrays; the band and the weight follow from the sigma as in the
  // frame's pixel table (TsdfVolume::integrate), which saves two gathers.
  const __m256 d0 = _mm256_mask_i32gather_ps(zero, prm.depth, pixel, live0, 4);
  const __m256 sigma = _mm256_mask_i32gather_ps(_mm256_set1_ps(1.0f), prm.sigma, pixel, live0, 4);
  return RowFront{Z, XN, YN, U, V, live0, d0, sigma, pixel};
}

/// The rest of a row's update (TsdfVolume::integrate's rules); returns the voxels updated.
__attribute__((target("avx2"))) inline int rowBack(const RowUpdateParams& prm, const RowFront& f, Voxel* row, std::int64_t& carved) {
  const __m256 Z = f.Z, XN = f.XN, YN = f.YN, U = f.U, V = f.V, d0 = f.d0, sigma = f.sigma;
  const __m256i pixel = f.pixel;
  __m256 live = f.live;
  if (none(live)) return 0;
  const __m256 zero = _mm256_setzero_ps();
  const __m256 band = _mm256_max_ps(_mm256_mul_ps(_mm256_set1_ps(prm.sigma_scale), sigma), _mm256_set1_ps(prm.truncation));
  const __m256 w = _mm256_min_ps(_mm256_max_ps(_mm256_div_ps(_mm256_set1_ps(prm.reference_sigma2), _mm256_mul_ps(sigma, sigma)),
                                               _mm256_set1_ps(1.0f / Voxel::kWeightScale)),
                                 _mm256_set1_ps(prm.max_weight));
  const __m256 behind = prm.behind_limit ? _mm256_mask_i32gather_ps(zero, prm.behind_limit, pixel, live, 4) : _mm256_set1_ps(INFINITY);
  live = _mm256_and_ps(live, _mm256_cmp_ps(d0, d0, _CMP_EQ_OQ));
  const __m256 dz0 = _mm256_sub_ps(d0, Z);
  const __m256 neg_two_band = _mm256_mul_ps(_mm256_set1_ps(-2.0f), band);
  const __m256 two_band = _mm256_mul_ps(_mm256_set1_ps(2.0f), band);
  live = _mm256_and_ps(live, _mm256_cmp_ps(dz0, neg_two_band, _CMP_NLT_UQ));  // not occluded by 2 bands
  if (none(live)) return 0;
  const __m256 far = _mm256_cmp_ps(dz0, two_band, _CMP_GT_OQ);

  // Voxels are {float sdf; uint16 weight_q; uint16 observations}: even words sdf, odd words
  // weight | observations << 16.
  float* words = reinterpret_cast<float*>(row);
  const __m256 a = _mm256_loadu_ps(words), b = _mm256_loadu_ps(words + 8);
  const __m256 sdf_old = evenLanes(a, b);
  const __m256i wo = _mm256_castps_si256(oddLanes(a, b));
  const __m256i weight_q = _mm256_and_si256(wo, _mm256_set1_epi32(0xFFFF));
  const __m256i observations = _mm256_srli_epi32(wo, 16);
  const __m256 has_weight = maskOf(_mm256_cmpgt_epi32(weight_q, _mm256_setzero_si256()));
  const __m256 may_carve = prm.carve ? has_weight : zero;

  // Free space more than two bands in front of the nearest pixel.
  const __m256 far_carve = _mm256_and_ps(_mm256_and_ps(live, far), may_carve);
  // The rest: bilinear depth where the four neighbours are valid and agree within the band,
  // else the nearest pixel (d0).
  const __m256 near = _mm256_andnot_ps(far, live);
  __m256 update = far_carve, carve_lanes = far_carve, sdf_new = band;
  __m256i obs_new = observations;
  if (!none(near)) {
    const __m256 fu0 = _mm256_floor_ps(U), fv0 = _mm256_floor_ps(V);
    const __m256i iu = _mm256_cvttps_epi32(fu0), iv = _mm256_cvttps_epi32(fv0);
    const __m256i minus_one = _mm256_set1_epi32(-1);
    const __m256i inside = _mm256_and_si256(
        _mm256_and_si256(_mm256_cmpgt_epi32(iu, minus_one), _mm256_cmpgt_epi32(iv, minus_one)),
        _mm256_and_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(prm.width - 1), iu), _mm256_cmpgt_epi32(_mm256_set1_epi32(prm.height - 1), iv)));
    const __m256 gm = _mm256_and_ps(near, maskOf(inside));
    const __m256i i00 = _mm256_add_epi32(_mm256_mullo_epi32(iv, _mm256_set1_epi32(prm.width)), iu);
    const __m256i i01 = _mm256_add_epi32(i00, _mm256_set1_epi32(prm.width));
    // Horizontal neighbours are adjacent: one 8-byte load per lane and row of the 2 x 2.
    const __m256i gm_i = _mm256_castps_si256(gm);
    const __m256d m_lo = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(gm_i)));
    const __m256d m_hi = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_extracti128_si256(gm_i, 1)));
    const double* pairs = reinterpret_cast<const double*>(prm.depth);  // read at float offsets (scale 4)
    const __m256d zero_d = _mm256_setzero_pd();
    const __m256 t0 = _mm256_castpd_ps(_mm256_mask_i32gather_pd(zero_d, pairs, _mm256_castsi256_si128(i00), m_lo, 4));
    const __m256 t1 = _mm256_castpd_ps(_mm256_mask_i32gather_pd(zero_d, pairs, _mm256_extracti128_si256(i00, 1), m_hi, 4));
    const __m256 b0 = _mm256_castpd_ps(_mm256_mask_i32gather_pd(zero_d, pairs, _mm256_castsi256_si128(i01), m_lo, 4));
    const __m256 b1 = _mm256_castpd_ps(_mm256_mask_i32gather_pd(zero_d, pairs, _mm256_extracti128_si256(i01, 1), m_hi, 4));
    const __m256 d00 = evenLanes(t0, t1), d10 = oddLanes(t0, t1), d01 = evenLanes(b0, b1), d11 = oddLanes(b0, b1);
    const __m256 lo = _mm256_min_ps(_mm256_min_ps(d00, d10), _mm256_min_ps(d01, d11));
    const __m256 hi = _mm256_max_ps(_mm256_max_ps(d00, d10), _mm256_max_ps(d01, d11));
    __m256 ok = _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(d00, d00, _CMP_EQ_OQ), _mm256_cmp_ps(d10, d10, _CMP_EQ_OQ)),
                              _mm256_and_ps(_mm256_cmp_ps(d01, d01, _CMP_EQ_OQ), _mm256_cmp_ps(d11, d11, _CMP_EQ_OQ)));
    ok = _mm256_and_ps(_mm256_and_ps(ok, gm), _mm256_cmp_ps(_mm256_sub_ps(hi, lo), band, _CMP_LE_OQ));
    const __m256 one = _mm256_set1_ps(1.0f);
    const __m256 fu = _mm256_sub_ps(U, fu0), fv = _mm256_sub_ps(V, fv0);
    const __m256 gu = _mm256_sub_ps(one, fu), gv = _mm256_sub_ps(one, fv);
    const __m256 top = _mm256_add_ps(_mm256_mul_ps(gu, d00), _mm256_mul_ps(fu, d10));
    const __m256 bottom = _mm256_add_ps(_mm256_mul_ps(gu, d01), _mm256_mul_ps(fu, d11));
    const __m256 bilinear = _mm256_add_ps(_mm256_mul_ps(gv, top), _mm256_mul_ps(fv, bottom));
    const __m256 d = _mm256_blendv_ps(d0, bilinear, ok);

    const __m256 lambda = _mm256_sqrt_ps(_mm256_add_ps(_mm256_add_ps(one, _mm256_mul_ps(XN, XN)), _mm256_mul_ps(YN, YN)));
    const __m256 sdf = _mm256_mul_ps(_mm256_sub_ps(d, Z), lambda);
    const __m256 sign = _mm256_set1_ps(-0.0f);
    const __m256 kept = _mm256_and_ps(near, _mm256_and_ps(_mm256_cmp_ps(sdf, _mm256_xor_ps(band, sign), _CMP_NLT_UQ),
                                                          _mm256_cmp_ps(sdf, _mm256_xor_ps(behind, sign), _CMP_NLT_UQ)));
    const __m256 in_front = _mm256_and_ps(kept, _mm256_cmp_ps(sdf, band, _CMP_GT_OQ));
    const __m256 near_carve = _mm256_and_ps(in_front, may_carve);
    const __m256 in_band = _mm256_andnot_ps(in_front, kept);
    sdf_new = _mm256_blendv_ps(band, sdf, in_band);
    update = _mm256_or_ps(update, _mm256_or_ps(near_carve, in_band));
    carve_lanes = _mm256_or_ps(carve_lanes, near_carve);
    // observations + 1 in the band, saturating at 65535
    const __m256i count = _mm256_and_si256(_mm256_castps_si256(in_band), _mm256_cmpgt_epi32(_mm256_set1_epi32(65535), observations));
    obs_new = _mm256_sub_epi32(observations, count);
  }
  const int updated_mask = _mm256_movemask_ps(update);
  if (updated_mask == 0) return 0;
  // Weighted running average; weight in units of 1/256, capped.
  const __m256 scale = _mm256_set1_ps(Voxel::kWeightScale);
  const __m256 W = _mm256_div_ps(_mm256_cvtepi32_ps(weight_q), scale);
  const __m256 W_sum = _mm256_add_ps(W, w);
  const __m256 sdf_avg = _mm256_div_ps(_mm256_add_ps(_mm256_mul_ps(W, sdf_old), _mm256_mul_ps(w, sdf_new)), W_sum);
  const __m256 capped = _mm256_min_ps(W_sum, _mm256_set1_ps(prm.max_weight));
  const __m256i wq_new = _mm256_and_si256(_mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(capped, scale), _mm256_set1_ps(0.5f))),
                                          _mm256_set1_epi32(0xFFFF));
  const __m256i wo_new = _mm256_or_si256(wq_new, _mm256_slli_epi32(obs_new, 16));
  const __m256 sdf_out = _mm256_blendv_ps(sdf_old, sdf_avg, update);
  const __m256 wo_out = _mm256_blendv_ps(_mm256_castsi256_ps(wo), _mm256_castsi256_ps(wo_new), update);
  const __m256 lo_pairs = _mm256_unpacklo_ps(sdf_out, wo_out), hi_pairs = _mm256_unpackhi_ps(sdf_out, wo_out);
  _mm256_storeu_ps(words, _mm256_permute2f128_ps(lo_pairs, hi_pairs, 0x20));
  _mm256_storeu_ps(words + 8, _mm256_permute2f128_ps(lo_pairs, hi_pairs, 0x31));
  carved += __builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(carve_lanes)));
  return __builtin_popcount(static_cast<unsigned>(updated_mask));
}

}  // namespace

__attribute__((target("avx2"))) int updateRowPairAvx2(const RowUpdateParams& prm, const Eigen::Vector3f& start0, const Eigen::Vector3f& start1,
                                                      const Eigen::Vector3f& step, Voxel* row0, Voxel* row1, std::int64_t& carved) {
  const RowFront f0 = rowFront(prm, start0, step), f1 = rowFront(prm, start1, step);
  return rowBack(prm, f0, row0, carved) + rowBack(prm, f1, row1, carved);
}

__attribute__((target("avx2"))) float blockMinSdfAvx2(const Voxel* block) {
  const float* words = reinterpret_cast<const float*>(block);
  __m256 lo = _mm256_set1_ps(INFINITY);
  for (int k = 0; k < TsdfVolume::kBlockVoxels; k += 8, words += 16) {
    const __m256 a = _mm256_loadu_ps(words), b = _mm256_loadu_ps(words + 8);
    const __m256 sdf = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));  // lane order does not matter for a minimum
    const __m256i wo = _mm256_castps_si256(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)));
    const __m256 observed = maskOf(_mm256_cmpgt_epi32(_mm256_and_si256(wo, _mm256_set1_epi32(0xFFFF)), _mm256_setzero_si256()));
    lo = _mm256_min_ps(lo, _mm256_blendv_ps(_mm256_set1_ps(INFINITY), sdf, observed));
  }
  const __m128 m4 = _mm_min_ps(_mm256_castps256_ps128(lo), _mm256_extractf128_ps(lo, 1));
  const __m128 m2 = _mm_min_ps(m4, _mm_movehl_ps(m4, m4));
  return _mm_cvtss_f32(_mm_min_ss(m2, _mm_shuffle_ps(m2, m2, 1)));
}

}  // namespace footfall::fusion::detail

#endif  // FOOTFALL_FUSION_AVX2

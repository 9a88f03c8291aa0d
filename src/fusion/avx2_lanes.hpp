#pragma once
// Private to the fusion module: lane helpers shared by its AVX2 kernels (voxel_row_avx2.cpp,
// ray_march_avx2.cpp). Include only where FOOTFALL_FUSION_AVX2 holds.
#include <immintrin.h>

namespace footfall::fusion::detail {

/// Words 0, 2, 4, ... of the sixteen in a, b (pairs of floats de-interleaved, e.g. the first
/// halves of eight 64-bit elements), in order.
__attribute__((target("avx2"))) inline __m256 evenLanes(__m256 a, __m256 b) {
  return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0))), 0xD8));
}
/// Words 1, 3, 5, ... (the second halves).
__attribute__((target("avx2"))) inline __m256 oddLanes(__m256 a, __m256 b) {
  return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1))), 0xD8));
}

}  // namespace footfall::fusion::detail

#pragma once
// Private to the fusion module.

namespace footfall::fusion {

/// floor() of a float or double well inside the int range, inline: baseline x86-64 has no
/// rounding instruction (SSE4.1), so std::floor is a library call in the voxel loops.
template <class Real>
inline int floorToInt(Real x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<Real>(i));
}

}  // namespace footfall::fusion

#include "footfall/fusion/mesh.hpp"

#include <array>

namespace footfall::fusion {

namespace {

// Cube corners (x, y, z bits) and the six tetrahedra sharing the main diagonal 0-7.
constexpr std::array<std::array<int, 4>, 6> kTets = {{{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7},
                                                      {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}}};

struct Corner {
  Eigen::Vector3f p;
  float s;
};

Eigen::Vector3f crossing(const Corner& a, const Corner& b) {
  const float t = a.s / (a.s - b.s);
  return a.p + t * (b.p - a.p);
}

void emit(TriangleMesh& mesh, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
          const Eigen::Vector3f& towards_free) {
  // Orient so that the normal points into free space (the + side).
  const Eigen::Vector3f n = (b - a).cross(c - a);
  const int i = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(a);
  if (n.dot(towards_free) >= 0) {
    mesh.vertices.push_back(b);
    mesh.vertices.push_back(c);
  } else {
    mesh.vertices.push_back(c);
    mesh.vertices.push_back(b);
  }
  mesh.triangles.emplace_back(i, i + 1, i + 2);
}

void polygonizeTet(TriangleMesh& mesh, const std::array<Corner, 4>& c) {
  int inside[4], outside[4], ni = 0, no = 0;
  for (int k = 0; k < 4; ++k) (c[k].s <= 0 ? inside[ni++] : outside[no++]) = k;
  if (ni == 0 || no == 0) return;
  Eigen::Vector3f free_c = Eigen::Vector3f::Zero(), occ_c = Eigen::Vector3f::Zero();
  for (int k = 0; k < no; ++k) free_c += c[outside[k]].p / float(no);
  for (int k = 0; k < ni; ++k) occ_c += c[inside[k]].p / float(ni);
  const Eigen::Vector3f towards_free = free_c - occ_c;
  if (ni == 1 || no == 1) {
    const bool one_in = ni == 1;
    const int apex = one_in ? inside[0] : outside[0];
    const int* others = one_in ? outside : inside;
    emit(mesh, crossing(c[apex], c[others[0]]), crossing(c[apex], c[others[1]]), crossing(c[apex], c[others[2]]),
         towards_free);
    return;
  }
  const Eigen::Vector3f p0 = crossing(c[inside[0]], c[outside[0]]), p1 = crossing(c[inside[0]], c[outside[1]]);
  const Eigen::Vector3f p2 = crossing(c[inside[1]], c[outside[1]]), p3 = crossing(c[inside[1]], c[outside[0]]);
  emit(mesh, p0, p1, p2, towards_free);
  emit(mesh, p0, p2, p3, towards_free);
}

}  // namespace

TriangleMesh extractMesh(const TsdfVolume& volume, double min_weight, int min_observations) {
  TriangleMesh mesh;
  const float min_q = static_cast<float>(min_weight) * Voxel::kWeightScale;
  const int kB = TsdfVolume::kBlock;
  for (int s = 0; s < volume.blockCount(); ++s) {
    if (!volume.storageBlockHasData(s)) continue;
    const Eigen::Vector3i base = volume.globalBlockOfStorage(s) * kB;
    for (int lz = 0; lz < kB; ++lz)
      for (int ly = 0; ly < kB; ++ly)
        for (int lx = 0; lx < kB; ++lx) {
          const Eigen::Vector3i g = base + Eigen::Vector3i(lx, ly, lz);
          std::array<Corner, 8> cube;
          bool ok = true, pos = false, neg = false;
          for (int k = 0; k < 8 && ok; ++k) {
            const Eigen::Vector3i gk = g + Eigen::Vector3i(k & 1, (k >> 1) & 1, (k >> 2) & 1);
            const Voxel* v = volume.voxel(gk);
            ok = v && TsdfVolume::usable(*v, min_q, min_observations);
            if (!ok) break;
            cube[k] = {volume.voxelCentre(gk).cast<float>(), v->sdf_m};
            (v->sdf_m > 0 ? pos : neg) = true;
          }
          if (!ok || !pos || !neg) continue;
          for (const auto& tet : kTets) polygonizeTet(mesh, {cube[tet[0]], cube[tet[1]], cube[tet[2]], cube[tet[3]]});
        }
  }
  return mesh;
}

}  // namespace footfall::fusion

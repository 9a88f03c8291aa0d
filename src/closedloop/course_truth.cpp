#include "footfall/closedloop/course_truth.hpp"

namespace footfall::closedloop {

terrain::GroundTruthQuery courseTruth(const sim::World& world) {
  const sim::RayScene* scene = &world.staticScene();
  const sim::Face* first = world.staticFaces().data();
  return [scene, first](double x, double y) -> std::optional<terrain::GroundTruthSurface> {
    const auto s = sim::surfaceAt(*scene, x, y);
    if (!s || !s->face) return std::nullopt;
    return terrain::GroundTruthSurface{static_cast<int>(s->face - first), s->face->plane.orientedUp(),
                                       s->face->kind == sim::SurfaceKind::Floor};
  };
}

}  // namespace footfall::closedloop

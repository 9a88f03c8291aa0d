#pragma once
// The ground truth of a simulated course as the point query of the terrain evaluation
// (terrain::evaluateRegions): what `footfall eval regions --course` and the course safety tests
// judge regions against.

#include "footfall/sim/world.hpp"
#include "footfall/terrain/evaluation.hpp"

namespace footfall::closedloop {

/// The top face of the world's static scene under (x, y): one id per face, its plane oriented up,
/// floor faces marked as floor. The query refers to `world`, which must outlive it.
terrain::GroundTruthQuery courseTruth(const sim::World& world);

}  // namespace footfall::closedloop

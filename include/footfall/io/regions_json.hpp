#pragma once
// regions.json: the safe-region set handed from segmentation to planning (docs/formats.md).

#include <filesystem>

#include "footfall/core/json.hpp"
#include "footfall/core/region.hpp"

namespace footfall::io {

Json regionsToJson(const RegionSet& regions);
/// Throws Error(Input) naming the JSON path of the first bad value (e.g. "regions[2].b").
RegionSet regionsFromJson(const Json& j, const std::string& source = "regions.json");

void writeRegions(const std::filesystem::path& file, const RegionSet& regions);
RegionSet readRegions(const std::filesystem::path& file);

}  // namespace footfall::io

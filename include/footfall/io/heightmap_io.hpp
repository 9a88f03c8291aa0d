#pragma once
// Heightmap on disk: a YAML sidecar (geometry, frame, layer file names) next to one TIFF per
// layer (float32 height and variance, uint16 observations, 3-channel float32 normals). Format
// in docs/formats.md.

#include <filesystem>

#include "footfall/core/heightmap.hpp"

namespace footfall::io {

/// Writes `yaml_path` and its layers `<stem>.height.tiff` etc. beside it. Refuses (Error(Io))
/// to overwrite a file that is not a footfall heightmap written earlier.
void writeHeightmap(const std::filesystem::path& yaml_path, const Heightmap& map);

/// Reads a heightmap written by writeHeightmap. Errors name the file and the problem
/// (missing layer file, wrong layer size or type, malformed sidecar).
Heightmap readHeightmap(const std::filesystem::path& yaml_path);

}  // namespace footfall::io

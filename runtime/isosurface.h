#pragma once

#include <glm/glm.hpp>

#include "runtime/mesh.h"
#include "runtime/volume_data.h"

namespace volscene {

/// Where and how finely to extract an iso-surface.
struct IsoSurfaceParameters {
  /// The iso-value in the classified range: data values mapped by valueRange to [0,1].
  float value = 0.5f;
  glm::vec2 valueRange{0.0f, 1.0f};
  /// Sample every `step` voxels along each axis (1: every voxel centre).
  int step = 1;
  /// Voxel index to the mesh's frame (the volume's local frame, usually).
  glm::mat4 indexToLocal{1.0f};
};

/// The iso-surface through the voxel centres' grid, by marching tetrahedra over the
/// Kuhn subdivision of each cell: that subdivision is shared by neighbouring cells, so the
/// surface has no ambiguous cases and no cracks, and shared edges give shared vertices
/// (a closed surface is watertight). Faces wind counter-clockwise seen from the low side;
/// vertex normals are the negated, normalised value gradient.
Mesh extractIsoSurface(const VolumeData& volume, const IsoSurfaceParameters& parameters);

}  // namespace volscene

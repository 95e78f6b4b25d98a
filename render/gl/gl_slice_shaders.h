#pragma once

// GLSL sources of the slicing methods (gl_slices.cpp).

#include <string>

namespace volscene::gl {

/// Slice proxy vertex shader: positions in NDC, each vertex carrying its slice's interval.
std::string sliceVertexShader();
/// One slice: per volume, one classified sample with the ray's path length through the
/// slice's interval, composited as premultiplied colour and opacity; `preIntegrated` looks
/// the segment up by its front and back values in a table per volume. Texture units from 2:
/// voxels, transfer functions, brick occupancy, pre-integration tables, one per volume each.
/// `fog`: each sample fogged by its distance (gl_fog.h).
std::string sliceFragmentShader(int volumeCount, bool preIntegrated, bool fog);
/// Translucent surface fragments as premultiplied colour, for "over" blending; `fog`: fogged.
std::string slabSurfaceFragmentShader(bool fog);

}  // namespace volscene::gl

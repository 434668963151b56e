// Every member of a label is derived as a copy of one member's geometry,
// stretched into the member's frame. Labels come from descriptors, which a
// part and its mirror image, or a sloped strip sheared the other way, can
// share; so each member is checked against the copy it would get, and one
// whose copy lies too far from it is never accepted silently: it is turned
// into a frame where the copy fits (a half or quarter turn the frame cues
// chose wrongly), or it is labelled apart.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "extractor/model.h"
#include "extractor/params.h"
#include "extractor/segment.h"

namespace sg::extract {

// The triangles of `source` carried from its frame into `frame`, stretched
// along each axis from the one box to the other: the copy a grammar derives
// when it inserts `source`'s geometry in `frame` (nine coordinates each).
std::vector<double> CarriedTriangles(const Model& m, const Component& source, const Frame& frame);

// The triangles of a component, nine coordinates each.
std::vector<double> TrianglesOf(const Model& m, const Component& c);

// How far `source`'s copy in `frame` lies from `target` (the larger of the two
// one-sided distances of corners, edge midpoints and centroids).
double CopyDeviation(const Model& m, const Component& source, const Component& target, const Frame& frame);

// The model's noise, measured without labels: the median out-of-plane
// residual of the far corner of adjacent triangles within 20 degrees of
// coplanar (0 on a clean model, whose flat faces are flat). Welded triangles.
double NoiseFloor(const Model& m, const std::vector<std::array<uint32_t, 3>>& welded);

// The tolerance for a member's copy: `fit` of its box diagonal, at least
// 24 times the noise floor (a noisy scan's copies differ by its noise), and
// never less than float noise on the model.
double CopyTolerance(const Model& m, const Component& c, double fit, double noise);

// Checks each member against its label's leader (the label's first
// component), refits or relabels the ones whose copy lies beyond the
// tolerance, and records each component's deviation. Keeps the components'
// order; new labels are numbered after the existing ones.
void VerifyLabels(const Model& m, const std::vector<std::array<uint32_t, 3>>& welded, Segmentation& seg,
                  const Params& params);

}  // namespace sg::extract

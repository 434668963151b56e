// Completion of a scan (paper §5.4). Two sources of new points, counted
// apart:
//  - consensus models: the members of one label are aligned onto their
//    leader (ICP), merged on a grid of the scan's spacing, a cell kept where
//    enough members have points (two of three or more, so that one member's
//    stray points do not spread), and the merged model is placed back on
//    every member; where it has a point and the member has none near, the
//    point is added, so a window occluded in one bay is filled from the
//    others;
//  - closed holes in planes: each planar segment is rasterised in its plane
//    (points of any segment near the plane count, so a window set into a
//    wall does not leave a hole); an empty region the segment surrounds and
//    that is small beside it, and a notch at its edge that a closing of the
//    raster by `close_radius` fills, are filled at the scan's spacing.
// Input points are kept as they are, with their colours and attributes;
// added points take those of the nearest input point and carry `completed` =
// 1 (consensus) or 2 (hole); every point gets its `segment` and `label`.
#pragma once

#include "extractor/points/cloud_segment.h"

namespace sg::extract::points {

struct CompletionOptions {
  bool consensus = true;
  bool holes = true;
  // A hole is filled when its area is at most this share of the segment's.
  double max_hole_share = 0.25;
  // Points within this many spacings (or three times the noise) of the
  // plane count for a plane's raster.
  double band = 10;
  // Notches and gaps at a plane's edge up to twice this share of the cloud's
  // diagonal wide are closed too (a morphological closing of its raster).
  double close_radius = 0.02;
  // A hole may reach the segment's edge: empty cells are outside only beyond
  // the convex hull of its points (else: when the raster's border reaches
  // them through empty cells).
  bool hull = true;
};

struct Completion {
  PointCloud cloud;
  size_t input_points = 0;
  size_t consensus_points = 0, hole_points = 0;
  int consensus_labels = 0;  // labels with two members or more
  size_t holes_filled = 0;
  double seconds = 0;
};

Completion Complete(const PointCloud& input, const CloudSegmentation& seg, const CompletionOptions& options,
                    IcpCache* cache = nullptr);

}  // namespace sg::extract::points

// D(Θ_D, C) = G, up to the text: the instance tree by bounding-box
// containment, subtree similarity (relabelling nodes whose subtrees differ,
// choosing representative instances), and the patterns of each
// representative's children (1-D rows, 2-D grids, rows that turn).
#pragma once

#include <string>
#include <vector>

#include "extractor/model.h"
#include "extractor/params.h"
#include "extractor/segment.h"

namespace sg::extract {

struct Node {
  int component = -1;  // -1: the root, the model's bounding box
  int parent = -1;
  std::vector<int> children;
  int label = -1;
  Frame frame;
};

// A child's place in its parent: its frame's origin in the parent's frame and
// its yaw relative to the parent's.
struct Placement {
  int node = -1;
  geo::Vec3 origin;
  double yaw = 0;
  geo::Vec3 size;
  // The centre of the child's box, and half its extent along axis k, in the parent's frame.
  geo::Vec3 Centre() const;
  double HalfExtent(int k) const;
};

struct Pattern {
  int label = -1;
  int dims = 1;
  // axis[0] is the inner (or only) axis of the parent's frame, axis[1] the outer.
  int axis[2] = {0, 1};
  int count[2] = {1, 1};
  double step[2] = {0, 0};
  // The first instance (lowest along every pattern axis).
  Placement first;
  // Yaw added per step along axis[0] (rows that turn; 1-D only).
  double yaw_step = 0;
  std::vector<int> members;
};

struct LabelRule {
  int label = -1;
  int representative = -1;  // node
  std::string name;
  std::vector<Pattern> patterns;
  std::vector<Placement> singles;
  int instances = 0;
  geo::Vec3 mean_size;
  bool terminal() const { return patterns.empty() && singles.empty(); }
};

struct Discovery {
  std::vector<Node> nodes;  // nodes[0] is the root
  std::vector<LabelRule> rules;  // by label
  int root_label = -1;
  // Labels after subtree similarity (before: the segmentation's).
  int labels_before = 0;
  int relabelled = 0;
  // Children that not every member of their parent's label has alike (same
  // size and place), moved to the root.
  int lifted = 0;
};

Discovery Discover(const Model& model, const Segmentation& seg, const Params& params);

// The labels reachable from the root through representatives, root first.
std::vector<int> ReachableLabels(const Discovery& d);

}  // namespace sg::extract

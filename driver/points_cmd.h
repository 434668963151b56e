// `splitgram segment`, `complete` and `sample`: S for point clouds, the
// completion of scans (extractor/points/), and synthetic scans of a grammar
// or mesh (holes and noise, with the removed points kept for scoring).
#pragma once

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>

#include "extractor/points/cloud_segment.h"
#include "extractor/points/complete.h"

namespace sg {

struct PointsArgs {
  std::string scan, out;
  std::string truth;  // an attribute holding ground-truth segments (segment)
  extract::points::CloudParams params;
  extract::points::CompletionOptions completion;
  bool no_consensus = false, no_holes = false, no_hull = false;
  bool json = false;
  // sample
  std::string model;
  uint64_t points = 200'000;
  double holes = 0, hole_radius = 0.03, noise = 0;
  uint64_t seed = 7;
};

// Registers both commands; `Run` is called for the one parsed.
struct PointsCommands {
  CLI::App* segment = nullptr;
  CLI::App* complete = nullptr;
  CLI::App* sample = nullptr;
  PointsArgs args;
  void Add(CLI::App& app);
  int Run(std::ostream& out, std::ostream& err);
};

}  // namespace sg

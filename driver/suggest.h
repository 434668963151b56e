// `splitgram suggest MODEL -n N -o DIR`: the paper's family of grammars. The
// space of grammar values is sampled (f at quasi-random points of Θ's box),
// the N grammars that differ most are written, each with a picture of the
// model coloured by its rules, and DIR/index.html puts them side by side so
// a user picks the one that fits their use.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "extractor/extract.h"
#include "runtime/interp/derive.h"
#include "runtime/render/render.h"

namespace sg {

struct SuggestArgs {
  std::string model;
  std::string out_dir;
  int count = 6;
  int samples = 200;
  // Two suggestions are at least this far apart (extract::GrammarDistance:
  // 0.2 is about 20 % in each grammar value).
  double min_difference = 0.2;
  std::vector<std::string> params;
  std::string from;
  std::string up = "auto";
  bool json = false;
  DeriveLimits limits;
};

int RunSuggest(const SuggestArgs& a, std::ostream& out, std::ostream& err);

// The model coloured by the rule each component went to, as a PNG (also
// what `extract --report` draws).
bool WriteLabelPng(const extract::Extraction& e, View view, const std::string& path, std::string& error);

}  // namespace sg

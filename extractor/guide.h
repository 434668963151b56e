// Guided proceduralization (the paper's section 3 and 6.3): the user states
// target grammar values Γ*, and the parameters Θ of the whole pipeline are
// searched for the grammar whose values Γ' come closest, with nlopt's
// LN_BOBYQA after a coarse quasi-random stage (docs/guided.md says why).
// Evaluations use f, the fast approximation of E∘P: Γ computed from the
// discovery itself, without writing or deriving the grammar.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>

#include "extractor/discover.h"
#include "extractor/evaluate.h"
#include "extractor/model.h"
#include "extractor/params.h"
#include "extractor/segment.h"

namespace sg::extract {

// Γ*: any subset of the four values, with weights.
struct Target {
  std::array<std::optional<double>, 4> value;  // alphabet, nonterminals, repetitions, components
  std::array<double, 4> weight{1, 1, 1, 1};
};

// `alphabet=6,nonterminals=3,repetitions=8,components=120` (any subset).
bool ParseTarget(const std::string& text, Target& out, std::string& error);
// `alphabet=2,components=0.5` (the others stay 1).
bool ParseWeights(const std::string& text, Target& out, std::string& error);
std::string FormatTarget(const Target& t);

// f(Θ): Γ of the grammar the discovery would be written as, computed from
// the discovery (the same rules, patterns and split-or-repeat decisions as
// Emit), so it equals E(P(Θ, M)) without emitting or deriving anything.
GrammarValues Approximate(const Model& model, const Discovery& d, const Params& params);

// Φ(Θ, Γ*): the weighted mean of |γ' - γ*| / max(γ*, 1) over the values given.
double Phi(const GrammarValues& reached, const Target& target);

struct GuideOptions {
  // Evaluations of f in all (coarse stage plus local searches).
  int max_evaluations = 400;
  // Quasi-random points of the coarse stage, and local searches from the best of them.
  int coarse = 48;
  int restarts = 3;
  // Called after each evaluation with (evaluations, best Φ).
  std::function<void(int, double)> progress;
};

struct GuideResult {
  Params params;
  GrammarValues reached;
  double phi = 0;
  int evaluations = 0;
  int segmentations = 0;  // S runs (the rest reused a cached segmentation)
  double seconds = 0;
};

// Searches Θ from `start` for the grammar closest to the target.
GuideResult Guide(const Model& model, const Target& target, const Params& start, const GuideOptions& options);

}  // namespace sg::extract

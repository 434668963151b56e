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
#include <vector>

#include "extractor/discover.h"
#include "extractor/evaluate.h"
#include "extractor/model.h"
#include "extractor/params.h"
#include "extractor/segment.h"

namespace sg::extract {

// Γ*: any subset of the four values, with weights.
// The values a target may ask for: the paper's four (alphabet,
// nonterminals, repetitions, components) and the count of patterns (repeat
// constructs), which keeps a noisy model's repetitions in as many patterns as
// the clean model's rather than in a few long ones.
constexpr int kTargetValues = 5;

struct Target {
  std::array<std::optional<double>, kTargetValues> value;  // alphabet, nonterminals, repetitions, components, patterns
  std::array<double, kTargetValues> weight{1, 1, 1, 1, 1};
};

// `alphabet=6,nonterminals=3,repetitions=8,components=120,patterns=20` (any subset).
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
  int max_evaluations = 1000;
  // Quasi-random points of the coarse stage (a larger budget goes to the
  // local stages, so that it refines what a smaller one found), and the local
  // searches from the best of them that share the budget (0: none); when those
  // converge early, further local searches start from the next best points
  // until their share is spent.
  int coarse = 48;
  int restarts = 3;
  // Coordinate scans from the best point after the local searches (which
  // leave them one round's worth of the budget); when both converge with
  // budget left, further local searches and scans alternate.
  bool scans = true;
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

// How much two grammars' values differ: the root mean square, over the
// four values, of ln(1 + a) - ln(1 + b) (0.2 is about 20 % apart in each;
// counts are compared by ratio, so 5 against 6 rules is as far as 50 against
// 60 components).
double GrammarDistance(const GrammarValues& a, const GrammarValues& b);

// The family of grammars of a model (the paper's section 7, "suggestions"):
// f at `start` and at `count` points of a Halton sequence over Θ's box.
struct GrammarSample {
  Params params;
  GrammarValues values;
};
std::vector<GrammarSample> SampleGrammars(const Model& model, const Params& start, int count,
                                          const std::function<void(int)>& progress = {});

// Up to n samples whose grammars differ most (farthest-point selection by
// GrammarDistance, from samples[0]); none closer than `min_separation` to
// another chosen. Indices into `samples`, in the order chosen.
std::vector<size_t> DistinctGrammars(const std::vector<GrammarSample>& samples, int n, double min_separation);

}  // namespace sg::extract

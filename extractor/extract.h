// The extractor's pipeline, P(Θ, M) = D(Θ_D, S(Θ_S, M)) followed by E: read
// the model, segment and label it, build the instance tree and its patterns,
// write the grammar and its assets, and evaluate the grammar's values Γ on
// the written text (compiled and derived like any other grammar).
#pragma once

#include <string>
#include <vector>

#include "extractor/discover.h"
#include "extractor/emit.h"
#include "extractor/evaluate.h"
#include "extractor/massing.h"
#include "extractor/model.h"
#include "extractor/params.h"
#include "extractor/segment.h"

namespace sg::extract {

struct StageTime {
  std::string stage;
  double seconds = 0;
  std::string summary;
};

struct Extraction {
  Model model;
  Segmentation segmentation;
  Discovery discovery;
  EmitResult emitted;
  GrammarValues values;
  std::vector<StageTime> stages;
  // Per label (discovery's), the farthest any member's derived copy of the
  // representative lies from the member, in model units (LabelDeviations).
  std::vector<double> label_deviation;
  // The massing found, and whether the grammar written is its form.
  Massing massing;
  bool massing_kept = false;
};

// How near the massing form's derivation must lie to the model to be kept,
// in percent of the diagonal (well inside the round-trip gate's 0.2 and 1).
// A fitted roof's own deviation (both ways, FitRoof) widens the Hausdorff
// bound to kRoofSlack times it, and the Chamfer bound to a fifth of that,
// when the parts on the roof have its area within kRoofCover.
constexpr double kMassingChamfer = 0.01, kMassingHausdorff = 0.05, kRoofSlack = 1.1, kRoofCover = 0.02;

// How far each label's members lie from the copies of its representative the
// grammar derives for them: the largest over its members, per label.
std::vector<double> LabelDeviations(const Model& m, const Segmentation& seg, const Discovery& d);

struct ExtractOptions {
  LoadOptions load;
  Params params;
  // The grammar's file name without `.sg` (default: the model's).
  std::string stem;
  // Try the massing form (extrude, comp(f), splits, roof operation) and keep
  // it when its derivation matches the model.
  bool massing = true;
  // Keep the massing form only when extracting its own derivation gives it
  // again (off for that inner extraction).
  bool massing_again = true;
  // Keep the massing form whenever one is found (the deviation is reported).
  bool massing_force = false;
  // Compare the massing form's derivation with the model (off only for the
  // inner extraction of the fixed-point check, whose geometry was compared).
  bool massing_measure = true;
  // Which footprints the massing tries (the inner extraction of the
  // fixed-point check tries the one the outer massing has).
  Footprints footprints = Footprints::Any;
};

// The massing step of ExtractModel: finds the massing, writes its form over
// the placement form, derives and compares it, and writes the placement form
// back when it does not match, or, over a polygon footprint, when it is worse
// than the placement form (`placed`, that form's derivation, when given) on
// what the round trip gates besides distance: the triangles its assets store
// and the colours.
bool TryMassing(Extraction& e, const std::string& out_dir, const std::string& stem, const ExtractOptions& options,
                std::string& error, const DeriveResult* placed = nullptr);

// The colours a massing over a polygon must keep: this share of its samples
// within ΔE 2 of the placement form's colours.
constexpr double kMassingColor = 0.99;

// Runs the pipeline and writes DIR/<stem>.sg with DIR/assets/<stem>/; false
// with a reason when the model cannot be read, the output cannot be written,
// or the written grammar does not compile or derive (which would be a bug:
// it is reported, never hidden).
bool Extract(const std::string& model_path, const std::string& out_dir, const ExtractOptions& options,
             Extraction& out, std::string& error);

// The same for a model already read (its `path` names the grammar and
// `@Extracted`): what a caller that searched Θ on the model writes, without
// reading the file again. `read_seconds` is reported as the read stage.
bool ExtractModel(Model model, double read_seconds, const std::string& out_dir, const ExtractOptions& options,
                  Extraction& out, std::string& error);

// The grammar's file name for a model: its stem, with characters other than
// letters, digits, - and _ turned into _.
std::string GrammarStem(const std::string& model_path);

// The Θ a command starts from: the defaults, then what the extracted grammar
// `from` records in `@Extracted` (when given), then each NAME=VALUE of `params`; false with a reason that names
// the flag (`--from ...`, `--param ...`).
bool StartParams(const std::string& from, const std::vector<std::string>& params, Params& out, std::string& error);

// Grammar values of a grammar file: compiled, derived on its recorded start
// shape (`@StartScope`) or the default lot, evaluated. `derived` receives the
// derivation when not null.
bool EvaluateFile(const std::string& path, GrammarValues& out, std::string& error, DeriveResult* derived = nullptr);

// The tables of --explain: each label's members and the file parts they came
// from, then the patterns and single placements of each rule.
std::string ExplainLabels(const Extraction& e);

// The model's triangles grouped by rule (one group per label), for a PNG
// coloured by label.
Mesh LabelledMesh(const Extraction& e);

// Per ground-truth class (a regular expression searched in the input's part
// names, e.g. IfcWindow or `pillar_[0-9]+$`),
// how many labels its members got and how pure those labels are.
struct ClassReport {
  std::string cls;
  int members = 0;
  int labels = 0;
  // Fraction of the members of the class's most common label that belong to the class.
  double purity = 0;
  // Members in the class's most common label.
  int largest = 0;
  // Element instances of the class (the part path up to the matching node:
  // one IfcWindow with its frame, sashes and panes) and how many labels their
  // largest components got.
  int elements = 0;
  int element_labels = 0;
};
std::vector<ClassReport> ReportClasses(const Extraction& e, const std::vector<std::string>& classes);
std::string FormatClassReport(const std::vector<ClassReport>& r);

}  // namespace sg::extract

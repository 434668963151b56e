#include "driver/suggest.h"

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <ostream>

#include <nlohmann/json.hpp>

#include "driver/roundtrip.h"
#include "extractor/guide.h"
#include "runtime/export/export.h"

namespace sg {

namespace fs = std::filesystem;

namespace {

// The parameters that differ from the defaults, as `name=value` pairs.
std::string Changed(const extract::Params& p) {
  extract::Params defaults;
  std::string s;
  for (int i = 0; i < extract::kParamCount; ++i) {
    const extract::ParamInfo& info = extract::InfoOf(static_cast<extract::ParamId>(i));
    double v = p.values[static_cast<size_t>(i)];
    if (v == defaults.values[static_cast<size_t>(i)]) continue;
    s += fmt::format("{}{}={:.4g}", s.empty() ? "" : ", ", info.name, v);
  }
  return s.empty() ? "the defaults" : s;
}

}  // namespace

bool WriteLabelPng(const extract::Extraction& e, View view, const std::string& path, std::string& error) {
  RenderOptions ro;
  ro.view = view;
  ro.color_by = ColorBy::Rule;
  Image image;
  return Render(extract::LabelledMesh(e), ro, image, error) && WritePng(image, path, error);
}

int RunSuggest(const SuggestArgs& a, std::ostream& out, std::ostream& err) {
  constexpr int kUsage = 2;
  if (a.model.empty() || a.out_dir.empty()) {
    err << "splitgram suggest: error: give a model and `-o DIR`\n";
    return kUsage;
  }
  if (a.count < 1 || a.count > 64) {
    err << fmt::format("splitgram suggest: error: -n {} is not between 1 and 64\n", a.count);
    return kUsage;
  }
  if (a.samples < a.count || a.samples > 20000) {
    err << fmt::format("splitgram suggest: error: --samples {} is not between -n ({}) and 20000\n", a.samples, a.count);
    return kUsage;
  }
  if (!(a.min_difference >= 0 && a.min_difference <= 10)) {
    err << fmt::format("splitgram suggest: error: --min-difference {} is not between 0 and 10\n", a.min_difference);
    return kUsage;
  }
  {
    std::error_code ec;
    if (fs::exists(a.out_dir, ec) && !fs::is_directory(a.out_dir, ec)) {
      err << fmt::format("splitgram suggest: error: `{}` exists and is not a folder\n", a.out_dir);
      return kUsage;
    }
  }
  extract::ExtractOptions o;
  o.load.up = a.up;
  o.load.limits = a.limits.mesh();
  std::string error;
  if (!extract::StartParams(a.from, a.params, o.params, error)) {
    err << "splitgram suggest: error: " << error << "\n";
    return kUsage;
  }
  extract::Model model;
  if (!extract::LoadModel(a.model, o.load, model, error)) {
    err << fmt::format("splitgram suggest: error: cannot read `{}`: {}\n", a.model, error);
    return kUsage;
  }
  const bool tty = ::isatty(2) != 0;
  std::vector<extract::GrammarSample> samples = extract::SampleGrammars(model, o.params, a.samples, [&](int k) {
    if (tty && k % 10 == 0) err << fmt::format("\rsampling grammars: {}/{}   ", k, a.samples) << std::flush;
  });
  if (tty) err << "\r" << std::string(40, ' ') << "\r";
  std::vector<size_t> chosen = extract::DistinctGrammars(samples, a.count, a.min_difference);
  if (static_cast<int>(chosen.size()) < a.count) {
    err << fmt::format(
        "splitgram suggest: note: only {} of the {} grammars sampled are {:g} or more apart\n",
        chosen.size(), samples.size(), a.min_difference);
  }
  // Everything is written into a staging folder beside DIR and moved into
  // place at the end, so a failure leaves no half-written suggestions.
  fs::path dir = fs::path(a.out_dir).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();  // "out/" is "out"
  fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  fs::path staging = parent / fmt::format(".{}.suggest-{}", dir.filename().string(), ::getpid());
  std::error_code ec;
  fs::remove_all(staging, ec);
  if (!fs::create_directories(staging, ec)) {
    err << fmt::format("splitgram suggest: error: cannot create `{}`: {}\n", staging.string(), ec.message());
    return kUsage;
  }
  auto fail = [&](const std::string& why) {
    fs::remove_all(staging, ec);
    err << "splitgram suggest: error: " << why << "\n";
    return kUsage;
  };
  const std::string stem = extract::GrammarStem(a.model);
  nlohmann::json listing = nlohmann::json::array();
  std::string cards;
  std::ostream& table = a.json ? err : out;
  table << fmt::format("{:<12} {:>8} {:>12} {:>11} {:>10} {:>9}  {}\n", "suggestion", "alphabet", "nonterminals",
                     "repetitions", "components", "nearest", "parameters");
  for (size_t k = 0; k < chosen.size(); ++k) {
    const extract::GrammarSample& s = samples[chosen[k]];
    std::string name = fmt::format("grammar-{}", k + 1);
    extract::ExtractOptions ko = o;
    ko.params = s.params;
    ko.stem = stem;
    extract::Extraction e;
    if (!extract::ExtractModel(model, 0, (staging / name).string(), ko, e, error)) return fail(error);
    for (const auto& [view, file] : {std::pair{View::Iso, "labels_iso.png"}, std::pair{View::Front, "labels_front.png"}}) {
      if (!WriteLabelPng(e, view, (staging / name / file).string(), error)) return fail(error);
    }
    // How far the nearest other suggestion is (what makes this one distinct).
    double nearest = 0;
    if (chosen.size() > 1) {
      nearest = 1e300;
      for (size_t j = 0; j < chosen.size(); ++j) {
        if (j != k) nearest = std::min(nearest, extract::GrammarDistance(s.values, samples[chosen[j]].values));
      }
    }
    const extract::GrammarValues& g = e.values;
    table << fmt::format("{:<12} {:>8g} {:>12g} {:>11.3f} {:>10g} {:>9.2f}  {}\n", name, g.alphabet, g.nonterminals,
                       g.repetitions, g.components, nearest, Changed(s.params));
    std::string grammar = name + "/" + stem + ".sg";
    listing.push_back({{"name", name},
                       {"grammar", grammar},
                       {"images", {name + "/labels_iso.png", name + "/labels_front.png"}},
                       {"values",
                        {{"alphabet", g.alphabet},
                         {"nonterminals", g.nonterminals},
                         {"repetitions", g.repetitions},
                         {"components", g.components}}},
                       {"rules", g.rules},
                       {"patterns", g.patterns},
                       {"params", s.params.ToString()},
                       {"nearest", nearest}});
    cards += fmt::format(
        "<figure>\n<a href=\"{0}\"><img src=\"{1}_iso.png\" alt=\"{2}: the model coloured by rule\">"
        "<img src=\"{1}_front.png\" alt=\"{2} from the front\"></a>\n"
        "<figcaption><b>{2}</b>: |&Sigma;| {3:g}, |N| {4:g}, repetitions {5:.2f}, |C| {6:g}; {7} rules, {8} patterns"
        "<br><small>&Theta;: {9}</small><br><code>splitgram extract {10} -o OUT --from {11}/{0}</code></figcaption>\n"
        "</figure>\n",
        EscapeMarkup(grammar), EscapeMarkup(name + "/labels"), name, g.alphabet, g.nonterminals, g.repetitions, g.components, g.rules,
        g.patterns, EscapeMarkup(Changed(s.params)), EscapeMarkup(a.model), EscapeMarkup(a.out_dir));
  }
  std::string html = fmt::format(
      "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>Grammars of {0}</title>\n<style>\n"
      "body {{ font-family: sans-serif; margin: 1.5em; }}\n"
      ".sheet {{ display: grid; grid-template-columns: repeat(auto-fill, minmax(560px, 1fr)); gap: 1em; }}\n"
      "figure {{ margin: 0; border: 1px solid #ccc; padding: 0.5em; }}\n"
      "img {{ width: 50%; }}\ncode {{ font-size: 0.8em; }}\n</style></head><body>\n"
      "<h1>Grammars of {0}</h1>\n<p>{1} grammars sampled; these {2} are the most different, each at least {3:g} from the others (the root mean square of the log ratios of the four grammar values). Each "
      "picture shows the model coloured by the rule its parts went to; the command under it extracts that grammar "
      "again.</p>\n<div class=\"sheet\">\n{4}</div>\n</body></html>\n",
      EscapeMarkup(a.model), samples.size(), chosen.size(), a.min_difference, cards);
  if (!WriteFileAtomic((staging / "index.html").string(), html, error)) return fail(error);
  if (!WriteFileAtomic((staging / "suggestions.json").string(), listing.dump(2) + "\n", error)) return fail(error);
  // Into place: earlier suggestions in DIR are replaced, other files kept.
  // (Entries are listed before any is removed or moved: a folder is not
  // changed while it is being read.)
  auto list = [&](const fs::path& folder) {
    std::vector<fs::path> entries;
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) entries.push_back(e.path());
    return entries;
  };
  fs::create_directories(dir, ec);
  for (const fs::path& old : list(dir)) {
    std::string n = old.filename().string();
    if (n == "index.html" || n == "suggestions.json" || n.rfind("grammar-", 0) == 0) fs::remove_all(old, ec);
  }
  for (const fs::path& entry : list(staging)) {
    fs::rename(entry, dir / entry.filename(), ec);
    if (ec) return fail(fmt::format("cannot move `{}` into `{}`: {}", entry.string(), dir.string(), ec.message()));
  }
  fs::remove_all(staging, ec);
  if (a.json) out << listing.dump(2) << "\n";
  err << fmt::format("wrote {} grammars and {}\n", chosen.size(), (dir / "index.html").string());
  return 0;
}

}  // namespace sg

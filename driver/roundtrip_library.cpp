// The library gate: `splitgram roundtrip` over many models at once, each in a
// process of its own (a model that crashes or hangs the reader fails its own
// case, and no state is shared between models), `--jobs` of them at a time,
// with one report in the models' order: text, JSON, JUnit, Markdown, heat
// maps of the failing models, and a baseline of every metric.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "driver/roundtrip.h"
#include "runtime/export/export.h"

extern char** environ;

namespace sg {

namespace fs = std::filesystem;

namespace {

constexpr int kExitOk = 0, kExitFailed = 1, kExitUsage = 2;

// One model of the gate and how it is checked.
struct GateCase {
  std::string name;
  std::string model;
  std::string grammar;  // empty: extract the model
  std::string up = "auto";
  std::string max_chamfer, max_hausdorff, min_fscore, min_iou;
  std::vector<std::string> params;  // NAME=VALUE
  bool check_idempotent = false;
};

// What a case's process gave.
struct GateResult {
  enum class Status { Pass, Fail, Error } status = Status::Error;
  nlohmann::json report;  // its --json report, when it printed one
  std::string error;      // why it could not run (Error), or its stderr's last words (Fail)
  std::vector<std::string> regressions;
};

// The formats a folder is searched for: what the mesh reader takes.
bool ReadableModel(const fs::path& p) {
  static const std::set<std::string> kExtensions = {".obj", ".glb", ".gltf", ".ply", ".off", ".stl", ".dae",
                                                    ".fbx", ".3ds", ".ifc", ".x3d", ".ac"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return kExtensions.count(ext) > 0;
}

// ---- Manifests -----------------------------------------------------------

// A TOML document as JSON, so that one validator serves both formats
// (toml++, which upstream fuzzes; Debian's toml11 3.7 read past the end of
// its buffer on a malformed literal string, found by fuzz_manifest).
nlohmann::json FromToml(const toml::node& v) {
  if (const toml::table* t = v.as_table()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, x] : *t) j[std::string(k.str())] = FromToml(x);
    return j;
  }
  if (const toml::array* a = v.as_array()) {
    nlohmann::json j = nlohmann::json::array();
    for (const toml::node& x : *a) j.push_back(FromToml(x));
    return j;
  }
  if (auto s = v.value_exact<std::string>()) return *s;
  if (auto i = v.value_exact<int64_t>()) return *i;
  if (auto d = v.value_exact<double>()) return *d;
  if (auto b = v.value_exact<bool>()) return *b;
  // Dates and times: no key takes one, so the check names the key.
  return nlohmann::json::array({"a date or time"});
}

// A manifest's text as JSON (TOML when `toml`); `where` names it in errors.
bool ParseManifest(const std::string& text, bool toml, const std::string& where, nlohmann::json& out, std::string& error) {
  try {
    if (toml) {
#if TOML_EXCEPTIONS
      out = FromToml(toml::parse(text, where));
#else
      toml::parse_result r = toml::parse(text, where);
      if (!r) throw std::runtime_error(std::string(r.error().description()));
      out = FromToml(r.table());
#endif
    } else {
      out = nlohmann::json::parse(text);
    }
  } catch (const std::exception& e) {
    error = fmt::format("the manifest `{}` does not parse: {}", where, e.what());
    return false;
  }
  if (!out.is_object()) {
    error = fmt::format("the manifest `{}` must be an object with `cases`", where);
    return false;
  }
  return true;
}

bool ReadManifest(const std::string& path, nlohmann::json& out, std::string& error) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    error = fmt::format("cannot read the manifest `{}`: {}", path, fs::exists(path, ec) ? "not a file" : "no such file");
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  if (ss.str().size() > (16u << 20)) {
    error = fmt::format("the manifest `{}` is over 16 MB", path);
    return false;
  }
  return ParseManifest(ss.str(), fs::path(path).extension() == ".toml", path, out, error);
}

// A threshold: a number (a length, or for the F-score and IoU a fraction) or
// a string as the command line takes it ("0.2%").
bool ThresholdText(const nlohmann::json& v, std::string& out) {
  if (v.is_string()) {
    out = v.get<std::string>();
    return true;
  }
  if (v.is_number()) {
    out = fmt::format("{}", v.get<double>());
    return true;
  }
  return false;
}

// The keys of a case (and, but `name`, `model` and `grammar`, of the defaults).
bool ApplyKeys(const nlohmann::json& obj, const std::string& where, bool is_case, const fs::path& base, GateCase& c,
               std::string& error) {
  auto bad = [&](const std::string& key, const char* want) {
    error = fmt::format("`{}.{}` must be {}", where, key, want);
    return false;
  };
  for (const auto& [key, v] : obj.items()) {
    if (key == "about") {
      if (!v.is_string()) return bad(key, "a string");
    } else if (is_case && (key == "name" || key == "model" || key == "grammar")) {
      if (!v.is_string() || v.get<std::string>().empty()) return bad(key, "a non-empty string");
      std::string s = v.get<std::string>();
      if (key == "name") {
        c.name = s;
      } else {
        fs::path p = fs::path(s).is_absolute() ? fs::path(s) : base / s;
        (key == "model" ? c.model : c.grammar) = p.lexically_normal().string();
      }
    } else if (key == "max_chamfer" || key == "max_hausdorff" || key == "min_fscore" || key == "min_iou") {
      std::string& slot = key == "max_chamfer" ? c.max_chamfer
                          : key == "max_hausdorff" ? c.max_hausdorff
                          : key == "min_fscore"    ? c.min_fscore
                                                   : c.min_iou;
      if (!ThresholdText(v, slot)) return bad(key, "a number or a string such as \"0.2%\"");
    } else if (key == "params") {
      if (!v.is_object()) return bad(key, "a table of parameter names and numbers");
      for (const auto& [name, value] : v.items()) {
        if (!value.is_number()) return bad(key + "." + name, "a number");
        c.params.push_back(fmt::format("{}={}", name, value.get<double>()));
      }
    } else if (key == "check_idempotent") {
      if (!v.is_boolean()) return bad(key, "true or false");
      c.check_idempotent = v.get<bool>();
    } else if (key == "up") {
      if (!v.is_string() || (v != "auto" && v != "y" && v != "z")) return bad(key, "\"auto\", \"y\" or \"z\"");
      c.up = v.get<std::string>();
    } else {
      error = fmt::format("`{}` has an unknown key `{}` (known: {}about, max_chamfer, max_hausdorff, min_fscore, min_iou, "
                          "params, check_idempotent, up)",
                          where, key, is_case ? "name, model, grammar, " : "");
      return false;
    }
  }
  return true;
}

bool CasesFromJson(const nlohmann::json& m, const std::string& path, const GateCase& command_line,
                   std::vector<GateCase>& cases, std::string& error) {
  const fs::path base = fs::path(path).parent_path();
  GateCase defaults = command_line;
  for (const auto& [key, v] : m.items()) {
    if (key != "about" && key != "defaults" && key != "cases") {
      error = fmt::format("{}: unknown key `{}` (known: about, defaults, cases)", path, key);
      return false;
    }
  }
  if (m.contains("about") && !m["about"].is_string()) {
    error = fmt::format("{}: `about` must be a string", path);
    return false;
  }
  if (m.contains("defaults")) {
    if (!m["defaults"].is_object()) {
      error = fmt::format("{}: `defaults` must be a table", path);
      return false;
    }
    if (!ApplyKeys(m["defaults"], "defaults", false, base, defaults, error)) {
      error = path + ": " + error;
      return false;
    }
  }
  if (!m.contains("cases") || !m["cases"].is_array() || m["cases"].empty()) {
    error = fmt::format("{}: `cases` must be a non-empty array", path);
    return false;
  }
  std::set<std::string> names;
  for (size_t i = 0; i < m["cases"].size(); ++i) {
    const nlohmann::json& entry = m["cases"][i];
    std::string where = fmt::format("cases[{}]", i);
    if (!entry.is_object()) {
      error = fmt::format("{}: `{}` must be a table", path, where);
      return false;
    }
    GateCase c = defaults;
    if (!ApplyKeys(entry, where, true, base, c, error)) {
      error = path + ": " + error;
      return false;
    }
    if (c.model.empty()) {
      error = fmt::format("{}: `{}` has no `model`", path, where);
      return false;
    }
    if (c.name.empty()) c.name = fs::path(c.model).lexically_relative(base.empty() ? fs::path(".") : base).string();
    if (!names.insert(c.name).second) {
      error = fmt::format("{}: `{}.name` `{}` is used twice", path, where, c.name);
      return false;
    }
    cases.push_back(std::move(c));
  }
  return true;
}

bool CasesFromManifest(const std::string& path, const GateCase& command_line, std::vector<GateCase>& cases,
                       std::string& error) {
  nlohmann::json m;
  return ReadManifest(path, m, error) && CasesFromJson(m, path, command_line, cases, error);
}

// Files as given; folders searched recursively, each model named by its path
// below the folder; sorted, so the order does not depend on the file system.
bool CasesFromPaths(const std::vector<std::string>& inputs, const GateCase& command_line, std::vector<GateCase>& cases,
                    std::string& error) {
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      std::vector<fs::path> found;
      for (fs::recursive_directory_iterator it(input, ec), end; !ec && it != end; it.increment(ec)) {
        if (it->is_regular_file(ec) && ReadableModel(it->path())) found.push_back(it->path());
      }
      if (ec) {
        error = fmt::format("cannot list `{}`: {}", input, ec.message());
        return false;
      }
      std::sort(found.begin(), found.end());
      if (found.empty()) {
        error = fmt::format("`{}` holds no model the reader takes", input);
        return false;
      }
      for (const fs::path& p : found) {
        GateCase c = command_line;
        c.model = p.string();
        c.name = p.lexically_relative(input).string();
        cases.push_back(std::move(c));
      }
    } else {
      // A file that does not exist still gets its case: it fails on its own.
      GateCase c = command_line;
      c.model = input;
      c.name = input;
      cases.push_back(std::move(c));
    }
  }
  return true;
}

// ---- Running the cases ---------------------------------------------------

std::string SafeFileName(const std::string& name) {
  std::string out;
  for (char ch : name) out += std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '.' ? ch : '_';
  return out;
}

std::vector<std::string> CaseArgv(const GateCase& c, const RoundtripArgs& a, const std::string& heatmap) {
  std::vector<std::string> v = {"splitgram", "roundtrip", c.model, "--json", "--up", c.up};
  if (!c.grammar.empty()) v.insert(v.end(), {"--grammar", c.grammar});
  for (const auto& [flag, value] : {std::pair{"--max-chamfer", &c.max_chamfer}, {"--max-hausdorff", &c.max_hausdorff},
                                    {"--min-fscore", &c.min_fscore}, {"--min-iou", &c.min_iou}}) {
    if (!value->empty()) v.insert(v.end(), {flag, *value});
  }
  for (const std::string& p : c.params) v.insert(v.end(), {"--param", p});
  if (c.check_idempotent) v.push_back("--check-idempotent");
  // Each job its share of the cores for the distances (the rest of a
  // round trip runs on one thread), unless the command line says.
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = a.options.threads > 0 ? a.options.threads : std::max(1, cores / std::max(1, a.jobs));
  v.insert(v.end(), {"--samples", std::to_string(a.options.samples), "--seed", std::to_string(a.options.seed),
                     "--worst-parts", std::to_string(a.options.worst_parts), "--threads", std::to_string(threads)});
  if (!a.tau.empty()) v.insert(v.end(), {"--tau", a.tau});
  if (!heatmap.empty()) v.insert(v.end(), {"--heatmap", heatmap, "--heatmap-if-failing"});
  return v;
}

pid_t Spawn(const std::vector<std::string>& argv, const std::string& out_file, const std::string& err_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const std::string& s : argv) args.push_back(const_cast<char*>(s.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The last line of a process's stderr that says what went wrong.
std::string LastWords(const std::string& err) {
  std::string best;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("splitgram roundtrip: ", 0) == 0) best = line.substr(21);
  }
  if (best.empty()) {
    size_t end = err.find_last_not_of(" \n");
    size_t start = end == std::string::npos ? std::string::npos : err.find_last_of('\n', end);
    best = end == std::string::npos ? "" : err.substr(start == std::string::npos ? 0 : start + 1, end - (start == std::string::npos ? 0 : start + 1) + 1);
  }
  return best;
}

GateResult Collect(int status, const fs::path& out_file, const fs::path& err_file, bool keeps_grammar) {
  GateResult r;
  std::string err = ReadText(err_file);
  if (!WIFEXITED(status)) {
    r.error = fmt::format("the check of this model stopped on signal {}", WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    return r;
  }
  int code = WEXITSTATUS(status);
  try {
    r.report = nlohmann::json::parse(ReadText(out_file));
  } catch (const std::exception&) {
    r.report = nullptr;
  }
  // The grammar of an extracted model lived in the process's temporary
  // folder, which is gone: its path would only make reports differ per run.
  if (r.report.is_object() && !keeps_grammar) r.report.erase("grammar");
  if (code == kExitOk && r.report.is_object()) {
    r.status = GateResult::Status::Pass;
  } else if (code == kExitFailed && r.report.is_object()) {
    r.status = GateResult::Status::Fail;
    r.error = LastWords(err);
  } else {
    // A grammar that does not check, a model that cannot be read: its own case fails.
    r.status = code == kExitFailed ? GateResult::Status::Fail : GateResult::Status::Error;
    r.error = LastWords(err);
    if (r.error.empty()) r.error = fmt::format("exited {}", code);
  }
  return r;
}

std::vector<GateResult> RunCases(const std::vector<GateCase>& cases, const RoundtripArgs& a, const fs::path& work) {
  std::vector<GateResult> results(cases.size());
  // Largest files first, so that the longest round trips do not start last
  // and run alone (reports keep the cases' order whatever the start order).
  std::vector<size_t> order(cases.size());
  std::vector<uintmax_t> bytes(cases.size(), 0);
  for (size_t i = 0; i < cases.size(); ++i) {
    order[i] = i;
    std::error_code ec;
    bytes[i] = fs::file_size(cases[i].model, ec);
    if (ec) bytes[i] = 0;
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return bytes[x] > bytes[y]; });
  std::map<pid_t, size_t> running;
  std::vector<std::chrono::steady_clock::time_point> started(cases.size());
  std::vector<bool> killed(cases.size(), false);
  size_t next = 0;
  auto files = [&](size_t i) { return std::pair{work / fmt::format("{}.out", i), work / fmt::format("{}.err", i)}; };
  while (next < cases.size() || !running.empty()) {
    while (next < cases.size() && static_cast<int>(running.size()) < a.jobs) {
      const size_t i = order[next++];
      std::string heat = a.artifacts.empty() ? "" : (fs::path(a.artifacts) / (SafeFileName(cases[i].name) + ".png")).string();
      auto [o, e] = files(i);
      pid_t pid = Spawn(CaseArgv(cases[i], a, heat), o.string(), e.string());
      if (pid < 0) {
        results[i].error = "could not start a process for it";
      } else {
        running[pid] = i;
        started[i] = std::chrono::steady_clock::now();
      }
    }
    if (running.empty()) continue;
    // Reap what has finished; a model over its time is stopped and fails
    // its own case (a gate must not hang on one model).
    int status = 0;
    pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid < 0) break;
    if (pid == 0) {
      const auto now = std::chrono::steady_clock::now();
      for (auto& [child, i] : running) {
        if (a.model_seconds > 0 && now - started[i] > std::chrono::duration<double>(a.model_seconds) && !killed[i]) {
          ::kill(child, SIGKILL);
          killed[i] = true;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const size_t i = it->second;
    auto [o, e] = files(i);
    results[i] = Collect(status, o, e, !cases[i].grammar.empty());
    if (killed[i]) {
      results[i] = GateResult();
      results[i].error = fmt::format("stopped after {} s (--model-seconds)", a.model_seconds);
      // What the stopped process could not clean up (roundtrip's temporary folders).
      std::error_code ec;
      for (const char* what : {"splitgram-roundtrip-{}", "splitgram-idempotent-{}"}) {
        fs::remove_all(fs::temp_directory_path() / fmt::format(fmt::runtime(what), pid), ec);
      }
    }
    running.erase(it);
  }
  return results;
}

// ---- Baselines -----------------------------------------------------------

// The metrics a baseline keeps per model: distances relative to the diagonal.
nlohmann::json BaselineEntry(const nlohmann::json& report) {
  nlohmann::json e;
  e["chamfer"] = report["metrics"]["relative"]["chamfer"];
  e["hausdorff"] = report["metrics"]["relative"]["hausdorff"];
  e["fscore"] = report["metrics"]["fscore"];
  e["stored_triangles"] = report["compression"]["triangles_ratio"];
  return e;
}

// Metrics worse than the baseline by more than `tol` (relative), with a floor
// under which a change is float noise: a millionth of the diagonal, a
// thousandth of the stored share, a ten-thousandth of the F-score.
std::vector<std::string> Regressions(const nlohmann::json& now, const nlohmann::json& before, double tol) {
  std::vector<std::string> out;
  struct Metric {
    const char* name;
    bool lower_is_better;
    double floor;
    bool percent;
  };
  for (const Metric& m : {Metric{"chamfer", true, 1e-6, true}, Metric{"hausdorff", true, 1e-6, true},
                          Metric{"stored_triangles", true, 1e-3, false}, Metric{"fscore", false, 1e-4, false}}) {
    if (!before.contains(m.name) || !before[m.name].is_number() || !now[m.name].is_number()) continue;
    double b = before[m.name].get<double>(), n = now[m.name].get<double>();
    bool worse = m.lower_is_better ? n > b * (1 + tol) + m.floor : n < b * (1 - tol) - m.floor;
    if (!worse) continue;
    double scale = m.percent ? 100 : 1;
    out.push_back(fmt::format("{} {:.6g}{} against {:.6g}{} in the baseline ({:+.1f}%)", m.name, scale * n, m.percent ? "%" : "",
                              scale * b, m.percent ? "%" : "", b != 0 ? 100 * (n - b) / b : 100.0));
  }
  return out;
}

// ---- Reports -------------------------------------------------------------

const char* StatusName(GateResult::Status s) {
  return s == GateResult::Status::Pass ? "pass" : s == GateResult::Status::Fail ? "fail" : "error";
}

double Rel(const nlohmann::json& r, const char* metric) {
  return r.is_object() ? r["metrics"]["relative"][metric].get<double>() : 0;
}

// The worst part of either mesh, as "Beam#0 (derived) 0.55".
std::string WorstPart(const nlohmann::json& r) {
  if (!r.is_object()) return "";
  const nlohmann::json* best = nullptr;
  std::string side;
  for (const auto& [key, who] : {std::pair{"worst_parts_a", "model"}, std::pair{"worst_parts_b", "derived"}}) {
    const nlohmann::json& list = r["metrics"][key];
    if (list.is_array() && !list.empty() && (!best || list[0]["distance"].get<double>() > (*best)["distance"].get<double>())) {
      best = &list[0];
      side = who;
    }
  }
  if (!best) return "";
  return fmt::format("{} ({}) {:.4g}", (*best)["name"].get<std::string>(), side, (*best)["distance"].get<double>());
}

// Why a case failed, in one line: the failing thresholds with their values
// and limits, the worst parts, the regressions, or the error.
std::string FailureMessage(const GateCase& c, const GateResult& r) {
  std::vector<std::string> why;
  if (r.report.is_object()) {
    double diag = r.report["metrics"]["diagonal"].get<double>();
    for (const auto& t : r.report["thresholds"]) {
      if (t["pass"].get<bool>()) continue;
      bool length = t["metric"] == "chamfer" || t["metric"] == "hausdorff";
      why.push_back(fmt::format("{} {:.6g}{} against the limit {:.6g} ({})", t["metric"].get<std::string>(),
                                t["value"].get<double>(),
                                length && diag > 0 ? fmt::format(" ({:.4f}% of the diagonal)", 100 * t["value"].get<double>() / diag) : "",
                                t["limit"].get<double>(), t["given"].get<std::string>()));
    }
    if (r.report.contains("idempotent") && !r.report["idempotent"].get<bool>()) {
      why.push_back("extracting the derived model does not give the same grammar values and patterns");
    }
    std::string worst = WorstPart(r.report);
    if (!why.empty() && !worst.empty()) why.back() += "; worst part: " + worst;
  }
  for (const std::string& g : r.regressions) why.push_back("regression: " + g);
  if (why.empty() && !r.error.empty()) why.push_back(r.error);
  std::string s;
  for (const std::string& w : why) s += (s.empty() ? "" : "; ") + w;
  return s.empty() ? fmt::format("{} failed", c.name) : s;
}

std::string JUnit(const std::vector<GateCase>& cases, const std::vector<GateResult>& results) {
  size_t failures = 0, errors = 0;
  std::string body;
  for (size_t i = 0; i < cases.size(); ++i) {
    const GateResult& r = results[i];
    body += fmt::format("  <testcase classname=\"roundtrip\" name=\"{}\" time=\"0\">", EscapeMarkup(cases[i].name));
    if (r.report.is_object()) {
      body += fmt::format("<system-out>chamfer {:.6g}% hausdorff {:.6g}% fscore {:.6g} stored {:.6g}</system-out>",
                          100 * Rel(r.report, "chamfer"), 100 * Rel(r.report, "hausdorff"),
                          r.report["metrics"]["fscore"].get<double>(), r.report["compression"]["triangles_ratio"].get<double>());
    }
    if (r.status == GateResult::Status::Fail) {
      ++failures;
      body += fmt::format("<failure message=\"{}\"/>", EscapeMarkup(FailureMessage(cases[i], r)));
    } else if (r.status == GateResult::Status::Error) {
      ++errors;
      body += fmt::format("<error message=\"{}\"/>", EscapeMarkup(FailureMessage(cases[i], r)));
    }
    body += "</testcase>\n";
  }
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"splitgram roundtrip\" tests=\"{}\" failures=\"{}\" "
      "errors=\"{}\">\n{}</testsuite>\n",
      cases.size(), failures, errors, body);
}

std::string MarkdownSummary(const std::vector<GateCase>& cases, const std::vector<GateResult>& results, size_t passed) {
  std::string s = fmt::format("### splitgram roundtrip: {} of {} models pass\n\n", passed, cases.size());
  s += "| model | result | Chamfer | Hausdorff | F-score | stored | worst part | why |\n";
  s += "|---|---|---:|---:|---:|---:|---|---|\n";
  auto cell = [](std::string t) {
    std::string o;
    for (char ch : t) {
      o += ch == '|' ? std::string("\\|") : ch == '\n' ? std::string(" ") : ch == '<' ? std::string("&lt;") : ch == '>' ? std::string("&gt;") : std::string(1, ch);
    }
    return o;
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const GateResult& r = results[i];
    std::string result = r.status == GateResult::Status::Pass ? "pass" : r.status == GateResult::Status::Fail ? "**FAIL**" : "**ERROR**";
    if (r.report.is_object()) {
      s += fmt::format("| `{}` | {} | {:.4f}% | {:.4f}% | {:.4f} | {:.3f} | {} | {} |\n", cell(cases[i].name), result,
                       100 * Rel(r.report, "chamfer"), 100 * Rel(r.report, "hausdorff"), r.report["metrics"]["fscore"].get<double>(),
                       r.report["compression"]["triangles_ratio"].get<double>(), cell(WorstPart(r.report)),
                       r.status == GateResult::Status::Pass ? "" : cell(FailureMessage(cases[i], r)));
    } else {
      s += fmt::format("| `{}` | {} | | | | | | {} |\n", cell(cases[i].name), result, cell(FailureMessage(cases[i], r)));
    }
  }
  return s;
}

}  // namespace

bool CheckManifestText(const std::string& text, bool toml, std::string& error) {
  nlohmann::json m;
  std::vector<GateCase> cases;
  return ParseManifest(text, toml, "manifest", m, error) && CasesFromJson(m, "manifest", GateCase(), cases, error);
}

int RunRoundtripLibrary(const RoundtripArgs& a, std::ostream& out, std::ostream& err) {
  std::string error;
  auto usage = [&](const std::string& why) {
    err << "splitgram roundtrip: error: " << why << "\n";
    return kExitUsage;
  };
  if (!a.grammar.empty()) return usage("--grammar checks one model; in a library run give each model's grammar in --manifest");
  if (!a.out_dir.empty()) return usage("-o keeps one model's grammar; a library run has many");
  if (!a.junit.empty() && a.junit == a.summary_md) return usage("--junit and --summary-md name the same file");
  if (a.update_baseline && a.baseline.empty()) return usage("--update-baseline needs --baseline FILE");
  if (!a.manifest.empty() && !a.models.empty()) return usage("give models and folders, or --manifest, not both");
  if (a.manifest.empty() && a.models.empty()) return usage("give a model, a folder or --manifest");
  double tolerance = 0;
  {
    std::string t = a.max_regression;
    bool percent = !t.empty() && t.back() == '%';
    if (percent) t.pop_back();
    char* end = nullptr;
    double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || !std::isfinite(v) || v < 0) return usage(fmt::format("--max-regression `{}` is not a number or a percentage", a.max_regression));
    tolerance = percent ? v / 100 : v;
  }
  GateCase command_line;
  command_line.up = a.up;
  command_line.max_chamfer = a.max_chamfer;
  command_line.max_hausdorff = a.max_hausdorff;
  command_line.min_fscore = a.min_fscore;
  command_line.min_iou = a.min_iou;
  command_line.params = a.params;
  command_line.check_idempotent = a.check_idempotent;
  std::vector<GateCase> cases;
  if (!a.manifest.empty() ? !CasesFromManifest(a.manifest, command_line, cases, error)
                          : !CasesFromPaths(a.models, command_line, cases, error)) {
    return usage(error);
  }
  nlohmann::json baseline = nlohmann::json::object();
  if (!a.baseline.empty() && fs::exists(a.baseline)) {
    try {
      std::ifstream in(a.baseline);
      baseline = nlohmann::json::parse(in);
      if (!baseline.is_object() || !baseline.contains("models") || !baseline["models"].is_object()) throw std::runtime_error("no `models` table");
    } catch (const std::exception& e) {
      return usage(fmt::format("the baseline `{}` does not parse: {}", a.baseline, e.what()));
    }
  } else if (!a.baseline.empty() && !a.update_baseline) {
    return usage(fmt::format("cannot read the baseline `{}`: no such file (--update-baseline writes it)", a.baseline));
  }
  std::error_code ec;
  if (!a.artifacts.empty()) {
    fs::create_directories(a.artifacts, ec);
    if (ec) return usage(fmt::format("cannot create `{}`: {}", a.artifacts, ec.message()));
  }
  fs::path work = fs::temp_directory_path() / fmt::format("splitgram-gate-{}", ::getpid());
  fs::create_directories(work, ec);
  std::vector<GateResult> results = RunCases(cases, a, work);
  fs::remove_all(work, ec);
  // Baselines: a model worse than its stored metrics fails, under the thresholds too.
  nlohmann::json fresh = nlohmann::json::object();
  for (size_t i = 0; i < cases.size(); ++i) {
    GateResult& r = results[i];
    if (!r.report.is_object()) continue;
    nlohmann::json entry = BaselineEntry(r.report);
    fresh[cases[i].name] = entry;
    if (!a.update_baseline && baseline["models"].contains(cases[i].name)) {
      r.regressions = Regressions(entry, baseline["models"][cases[i].name], tolerance);
      if (!r.regressions.empty() && r.status == GateResult::Status::Pass) r.status = GateResult::Status::Fail;
    }
  }
  size_t passed = 0;
  for (const GateResult& r : results) passed += r.status == GateResult::Status::Pass;
  const size_t failed = cases.size() - passed;
  if (a.json) {
    nlohmann::ordered_json j;
    j["cases"] = nlohmann::ordered_json::array();
    for (size_t i = 0; i < cases.size(); ++i) {
      nlohmann::ordered_json c;
      c["name"] = cases[i].name;
      c["model"] = cases[i].model;
      c["status"] = StatusName(results[i].status);
      if (results[i].status != GateResult::Status::Pass) c["message"] = FailureMessage(cases[i], results[i]);
      if (!results[i].regressions.empty()) c["regressions"] = results[i].regressions;
      if (results[i].report.is_object()) c["report"] = results[i].report;
      j["cases"].push_back(c);
    }
    j["passed"] = passed;
    j["failed"] = failed;
    out << j.dump() << "\n";
  } else {
    for (size_t i = 0; i < cases.size(); ++i) {
      const GateResult& r = results[i];
      if (r.report.is_object()) {
        out << fmt::format("{:<5} {:<40} chamfer {:.4f}%  hausdorff {:.4f}%  F {:.4f}  stored {:.3f}{}\n",
                           r.status == GateResult::Status::Pass ? "PASS" : "FAIL", cases[i].name, 100 * Rel(r.report, "chamfer"),
                           100 * Rel(r.report, "hausdorff"), r.report["metrics"]["fscore"].get<double>(),
                           r.report["compression"]["triangles_ratio"].get<double>(),
                           r.status == GateResult::Status::Pass ? "" : "\n      " + FailureMessage(cases[i], r));
      } else {
        out << fmt::format("{:<5} {:<40} {}\n", r.status == GateResult::Status::Fail ? "FAIL" : "ERROR", cases[i].name,
                           FailureMessage(cases[i], r));
      }
    }
    out << fmt::format("roundtrip: {} passed, {} failed\n", passed, failed);
  }
  if (!a.junit.empty() && !WriteFileAtomic(a.junit, JUnit(cases, results), error)) return usage(error);
  if (!a.summary_md.empty() && !WriteFileAtomic(a.summary_md, MarkdownSummary(cases, results, passed), error)) return usage(error);
  if (a.update_baseline) {
    nlohmann::json file;
    file["about"] = "splitgram roundtrip --baseline: per model, Chamfer and Hausdorff as fractions of the diagonal, the "
                    "F-score and the share of triangles stored; rewritten by --update-baseline";
    file["models"] = fresh;
    if (!WriteFileAtomic(a.baseline, file.dump(2) + "\n", error)) return usage(error);
    err << fmt::format("wrote {} ({} models)\n", a.baseline, fresh.size());
  }
  return failed == 0 ? kExitOk : kExitFailed;
}

}  // namespace sg

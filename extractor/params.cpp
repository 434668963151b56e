#include "extractor/params.h"

#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

namespace sg::extract {

namespace {
constexpr ParamInfo kInfos[] = {
#define PARAM(id, name, stage, def, lo, hi, integer, doc) {name, #stage[0], def, lo, hi, integer, doc},
#include "extractor/params.def"
#undef PARAM
};
}  // namespace

const ParamInfo& InfoOf(ParamId id) { return kInfos[static_cast<int>(id)]; }

Params::Params() {
  for (int i = 0; i < kParamCount; ++i) values[static_cast<size_t>(i)] = kInfos[i].def;
}

bool Params::Set(const std::string& assignment, std::string& error) {
  size_t eq = assignment.find('=');
  if (eq == std::string::npos) {
    error = fmt::format("`{}` is not NAME=VALUE", assignment);
    return false;
  }
  std::string name = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  if (name.rfind("theta_", 0) == 0) name = name.substr(6);
  for (int i = 0; i < kParamCount; ++i) {
    const ParamInfo& p = kInfos[i];
    if (name != p.name) continue;
    char* end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
      error = fmt::format("parameter `{}`: `{}` is not a number", name, text);
      return false;
    }
    if (v < p.lo || v > p.hi) {
      error = fmt::format("parameter `{}` = {} is outside its range [{}, {}]", name, v, p.lo, p.hi);
      return false;
    }
    values[static_cast<size_t>(i)] = p.integer ? std::round(v) : v;
    return true;
  }
  std::string names;
  for (const ParamInfo& p : kInfos) names += fmt::format("{}{}", names.empty() ? "" : ", ", p.name);
  error = fmt::format("unknown parameter `{}` (the parameters are {})", name, names);
  return false;
}

std::string Params::ToString() const {
  std::string out;
  for (int i = 0; i < kParamCount; ++i) {
    out += fmt::format("{}{}={}", i ? ", " : "", kInfos[i].name, values[static_cast<size_t>(i)]);
  }
  return out;
}

std::string ParamTable() {
  std::string out = fmt::format("{:<6} {:<5} {:>9} {:>19}  {}\n", "name", "stage", "default", "range", "meaning");
  for (const ParamInfo& p : kInfos) {
    out += fmt::format("{:<6} {:<5} {:>9} {:>19}  {}\n", p.name, p.stage == 'S' ? "S" : "D", p.def,
                       fmt::format("[{}, {}]", p.lo, p.hi), p.doc);
  }
  return out;
}

}  // namespace sg::extract

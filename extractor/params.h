// Θ = Θ_S ∪ Θ_D: the extractor's parameters, declared in params.def.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace sg::extract {

enum class ParamId : int {
#define PARAM(id, name, stage, def, lo, hi, integer, doc) id,
#include "extractor/params.def"
#undef PARAM
  kCount
};
constexpr int kParamCount = static_cast<int>(ParamId::kCount);

struct ParamInfo {
  const char* name;
  char stage;  // 'S' or 'D'
  double def, lo, hi;
  bool integer;
  const char* doc;
};
const ParamInfo& InfoOf(ParamId id);

struct Params {
  std::array<double, kParamCount> values;
  Params();
  double operator[](ParamId id) const { return values[static_cast<size_t>(id)]; }
  double& operator[](ParamId id) { return values[static_cast<size_t>(id)]; }
  // `name=value`; false with a reason when the name is unknown, the value not
  // a number, or outside the parameter's bounds.
  bool Set(const std::string& assignment, std::string& error);
  // `geo=0.08, top=0.5, ...` in declaration order.
  std::string ToString() const;
};

// The parameter table as text (name, stage, default, range, meaning).
std::string ParamTable();

}  // namespace sg::extract

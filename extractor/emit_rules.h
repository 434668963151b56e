// Passes over the rules of an extracted grammar once they are written:
// rules that print alike are one, and a rule that only calls another that
// nothing else calls takes its body.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "compiler/ast/ast.h"

namespace sg::extract::detail {

// A rule name without its number: `Glass` of `Glass3`.
std::string NameBase(const std::string& name);

// Rules whose bodies print alike are one (the first keeps its name): a floor
// of one facade and of another that differ only in their span, and then
// facades that differ only in those floors. A label's rule (named in
// `labels`) is one only with a label's rule of its name but for the number:
// `Glass2 --> i("assets/x/Glass.glb")` is `Glass` when `Glass` places that
// asset too, while a `Door` and a `Window` that place one asset stay two.
void MergeEqualRules(std::vector<ast::Decl>& rules, const std::set<std::string>& labels = {});

// The rules of each family in `bases` (`Facade`, `Facade2`, ... by
// NameBase) renumbered from the base up in their order, where merging left
// gaps (`Facade2` alone is `Facade`); a name another declaration has is
// skipped.
void CompactNames(std::vector<ast::Decl>& rules, const std::set<std::string>& bases);

// `A --> B` where B is called from A alone (among `rules` and `others`): A
// takes B's body (`Roof --> Roof2`, `Roof2 --> color(...)` is
// `Roof --> color(...)`). Only rules of `rules` are inlined.
void InlineChains(std::vector<ast::Decl>& rules, const std::vector<ast::Decl>& others);

}  // namespace sg::extract::detail

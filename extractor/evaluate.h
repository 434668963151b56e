// E(G) = Γ: the grammar values of any grammar, extracted or hand-written.
//
//   alphabet      |Σ|  terminal symbols: rules reachable from the start rule
//                      that make no successor (they output their own shape),
//                      and leaf names (`Glass.`) that are not the name of a
//                      non-terminal rule;
//   nonterminals  |N|  reachable rules with successors (rules or leaves): the
//                      paper's nodes with fanout;
//   repetitions        the mean, over the repeat constructs the derivation
//                      applied (`{ ... }*` groups and repeat()), of the copies
//                      each application made;
//   components    |C|  terminal instances in the derivation.
//
// The first two are static; the last two come from deriving the grammar on
// its recorded start shape (`@StartScope`) or the default lot.
#pragma once

#include <string>

#include "compiler/ir/ir.h"
#include "runtime/interp/derive.h"

namespace sg::extract {

struct GrammarValues {
  double alphabet = 0;
  double nonterminals = 0;
  double repetitions = 0;
  double components = 0;
  // Also reported: rules reachable, repeat constructs applied, and the
  // terminal instances (= components).
  size_t rules = 0;
  size_t patterns = 0;
};

GrammarValues Evaluate(const ir::Program& program, const DeriveResult& derived);

std::string FormatValues(const GrammarValues& g);
std::string ValuesJson(const GrammarValues& g);

}  // namespace sg::extract

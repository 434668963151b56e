#include "extractor/evaluate.h"

#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace sg::extract {

GrammarValues Evaluate(const ir::Program& program, const DeriveResult& derived) {
  GrammarValues g;
  if (program.rules.empty()) return g;
  std::vector<bool> reached(program.rules.size(), false);
  std::vector<uint32_t> queue = {program.start_rule};
  reached[program.start_rule] = true;
  std::set<std::string> nonterminal_names, terminal_names, leaf_names;
  for (size_t i = 0; i < queue.size(); ++i) {
    const ir::Rule& r = program.rules[queue[i]];
    // A rule with successors (rules or leaves) has fanout: a non-terminal.
    bool calls = false;
    ir::ForEachInstr(r.body.get(), [&](const ir::Instr& in) {
      if (in.kind == ir::InstrKind::Call) {
        calls = true;
        if (in.target < reached.size() && !reached[in.target]) {
          reached[in.target] = true;
          queue.push_back(in.target);
        }
      } else if (in.kind == ir::InstrKind::Leaf && in.target < program.symbols.size()) {
        calls = true;
        leaf_names.insert(program.symbols[in.target].name);
      }
    });
    (calls ? nonterminal_names : terminal_names).insert(r.name);
  }
  for (const std::string& l : leaf_names) {
    if (!nonterminal_names.count(l)) terminal_names.insert(l);
  }
  g.rules = queue.size();
  g.alphabet = static_cast<double>(terminal_names.size());
  g.nonterminals = static_cast<double>(nonterminal_names.size());
  uint64_t instances = 0;
  for (uint64_t n : derived.mesh.symbol_instances) instances += n;
  g.components = static_cast<double>(instances);
  double sum = 0;
  for (const PatternTally& t : derived.patterns) {
    if (t.applications == 0) continue;
    sum += static_cast<double>(t.copies) / static_cast<double>(t.applications);
    ++g.patterns;
  }
  g.repetitions = g.patterns ? sum / static_cast<double>(g.patterns) : 0;
  return g;
}

std::string FormatValues(const GrammarValues& g) {
  return fmt::format("alphabet |Σ| = {}, nonterminals |N| = {}, repetitions = {:.4g}, components |C| = {}", g.alphabet,
                     g.nonterminals, g.repetitions, g.components);
}

std::string ValuesJson(const GrammarValues& g) {
  nlohmann::ordered_json j;
  j["alphabet"] = g.alphabet;
  j["nonterminals"] = g.nonterminals;
  j["repetitions"] = g.repetitions;
  j["components"] = g.components;
  j["rules"] = g.rules;
  j["patterns"] = g.patterns;
  j["terminal_instances"] = g.components;
  return j.dump();
}

}  // namespace sg::extract

// Passes over the rules of an extracted grammar (emit_rules.h).
#include "extractor/emit_rules.h"

#include <algorithm>
#include <functional>
#include <map>

#include "compiler/ast/ast_print.h"

namespace sg::extract::detail {

std::string NameBase(const std::string& n) { return n.substr(0, n.find_last_not_of("0123456789") + 1); }

namespace {

// Calls `fn` on every rule call in a body: the elements, their children,
// their split parts and groups, and the case branches.
void ForEachCall(ast::Body& b, const std::function<void(ast::Element&)>& fn) {
  std::vector<ast::Element*> elements;
  for (ast::Element& e : b.elements) elements.push_back(&e);
  while (!elements.empty()) {
    ast::Element& e = *elements.back();
    elements.pop_back();
    if (e.kind == ast::ElementKind::Call && !e.leaf && !e.has_block) fn(e);
    for (ast::Element& c : e.children) elements.push_back(&c);
    std::vector<ast::Part*> parts;
    for (ast::Part& p : e.parts) parts.push_back(&p);
    while (!parts.empty()) {
      ast::Part* p = parts.back();
      parts.pop_back();
      if (p->body) ForEachCall(*p->body, fn);
      for (ast::Part& g : p->group) parts.push_back(&g);
    }
  }
  for (ast::Branch& br : b.branches) {
    if (br.body) ForEachCall(*br.body, fn);
  }
  if (b.otherwise) ForEachCall(*b.otherwise, fn);
}

void RenameIn(ast::Body& b, const std::map<std::string, std::string>& to) {
  auto rename = [&](ast::Element& e) {
    auto it = to.find(e.name);
    if (it != to.end()) e.name = it->second;
  };
  ForEachCall(b, rename);
}

}  // namespace

void MergeEqualRules(std::vector<ast::Decl>& rules, const std::set<std::string>& labels) {
  for (bool changed = true; changed;) {
    changed = false;
    std::map<std::string, std::string> first, to;
    for (ast::Decl& r : rules) {
      if (r.kind != ast::DeclKind::Rule || !r.annotations.empty() || !r.params.empty()) continue;
      ast::Decl copy;
      copy.kind = ast::DeclKind::Rule;
      copy.name = "_";
      copy.body = std::make_unique<ast::Body>();
      // Print the body through a file holding just it.
      ast::File f;
      f.decls.push_back(std::move(copy));
      std::swap(f.decls[0].body, r.body);
      SourceFile empty("_.sg", "");
      std::string text = ast::Print(f, empty);
      std::swap(f.decls[0].body, r.body);
      if (labels.count(r.name)) text = "label " + NameBase(r.name) + "\n" + text;
      auto [it, fresh] = first.emplace(text, r.name);
      if (!fresh) to[r.name] = it->second;
    }
    if (to.empty()) break;
    changed = true;
    std::vector<ast::Decl> kept;
    for (ast::Decl& r : rules) {
      if (r.kind == ast::DeclKind::Rule && to.count(r.name)) continue;
      if (r.body) RenameIn(*r.body, to);
      kept.push_back(std::move(r));
    }
    rules = std::move(kept);
  }
}

void CompactNames(std::vector<ast::Decl>& rules, const std::set<std::string>& bases) {
  std::set<std::string> taken;
  std::map<std::string, std::vector<std::pair<int, std::string>>> family;
  for (const ast::Decl& r : rules) {
    const std::string base = NameBase(r.name);
    if (r.kind == ast::DeclKind::Rule && bases.count(base)) {
      const int number = r.name.size() > base.size() ? std::stoi(r.name.substr(base.size())) : 1;
      family[base].push_back({number, r.name});
    } else {
      taken.insert(r.name);
    }
  }
  std::map<std::string, std::string> to;
  for (auto& [base, names] : family) {
    std::sort(names.begin(), names.end());
    int next = 1;
    for (const auto& [number, name] : names) {
      std::string want;
      do {
        want = next == 1 ? base : base + std::to_string(next);
        ++next;
      } while (taken.count(want));
      if (want != name) to[name] = want;
    }
  }
  if (to.empty()) return;
  for (ast::Decl& r : rules) {
    if (r.kind == ast::DeclKind::Rule && to.count(r.name)) r.name = to.at(r.name);
    if (r.body) RenameIn(*r.body, to);
  }
}

void InlineChains(std::vector<ast::Decl>& rules, const std::vector<ast::Decl>& others) {
  std::map<std::string, int> calls;
  auto one = [&](const ast::Element& e) { ++calls[e.name]; };
  auto count = [&](const std::vector<ast::Decl>& list) {
    for (const ast::Decl& r : list) {
      if (r.kind == ast::DeclKind::Rule && r.body) ForEachCall(*r.body, one);
    }
  };
  count(rules);
  count(others);
  std::map<std::string, ast::Decl*> by_name;
  for (ast::Decl& r : rules) {
    if (r.kind == ast::DeclKind::Rule) by_name[r.name] = &r;
  }
  std::set<std::string> gone;
  for (ast::Decl& a : rules) {
    if (a.kind != ast::DeclKind::Rule || !a.body || gone.count(a.name)) continue;
    const ast::Body& body = *a.body;
    if (body.elements.size() != 1 || !body.branches.empty() || body.otherwise) continue;
    const ast::Element& e = body.elements[0];
    if (e.kind != ast::ElementKind::Call || e.leaf || e.has_block || !e.args.empty()) continue;
    auto it = by_name.find(e.name);
    if (it == by_name.end() || it->second == &a || calls[e.name] != 1) continue;
    ast::Decl& b = *it->second;
    if (!b.annotations.empty() || !b.params.empty() || !b.body || gone.count(b.name)) continue;
    a.body = std::move(b.body);
    gone.insert(b.name);
  }
  if (gone.empty()) return;
  std::vector<ast::Decl> kept;
  for (ast::Decl& r : rules) {
    if (r.kind == ast::DeclKind::Rule && gone.count(r.name)) continue;
    kept.push_back(std::move(r));
  }
  rules = std::move(kept);
}

}  // namespace sg::extract::detail

#include "compiler/base/project.h"

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace sg {

namespace fs = std::filesystem;

namespace {

// weakly_canonical without exceptions (an odd path is kept as written).
fs::path Canon(const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) return p.lexically_normal();
  fs::path c = fs::weakly_canonical(abs, ec);
  return ec ? abs.lexically_normal() : c;
}

bool Exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

bool IsProjectRoot(const fs::path& dir, const fs::path& grammar) {
  if (Exists(dir / ".project")) return true;
  // The grammar lives in this folder's rules/ (at any depth).
  fs::path rules = dir / "rules";
  auto rel = grammar.lexically_relative(rules);
  return !rel.empty() && *rel.begin() != ".." && Exists(rules);
}

}  // namespace

Project Project::Of(const std::string& grammar_path, const ProjectOptions& options) {
  Project p;
  p.allow_outside_ = options.allow_outside;
  fs::path grammar = Canon(grammar_path);
  fs::path root;
  if (!options.dir.empty()) {
    root = Canon(options.dir);
  } else {
    for (fs::path dir = grammar.parent_path(); !dir.empty(); dir = dir.parent_path()) {
      if (IsProjectRoot(dir, grammar)) {
        root = dir;
        break;
      }
      if (dir == dir.root_path()) break;
    }
    if (root.empty()) root = grammar.parent_path();
  }
  p.root_ = root.string();
  p.name_ = root.filename().string();
  return p;
}

Project Project::At(const std::string& root, bool allow_outside) {
  Project p;
  // Canonical, as Of() makes it, so that Contains compares like with like.
  p.root_ = Canon(root).string();
  p.name_ = fs::path(p.root_).filename().string();
  p.allow_outside_ = allow_outside;
  return p;
}

bool Project::Contains(const std::string& path) const {
  fs::path rel = Canon(path).lexically_relative(root_);
  return !rel.empty() && *rel.begin() != ".." && !rel.is_absolute();
}

Project::Resolved Project::Resolve(const std::string& from_dir, const std::string& text, Kind kind) const {
  Resolved r;
  if (text.empty()) {
    r.error = "the path is empty";
    return r;
  }
  fs::path written(text);
  std::vector<fs::path> candidates;
  if (!text.empty() && text[0] == '/') {
    auto it = written.begin();
    ++it;  // the root "/"
    std::string first = it == written.end() ? std::string() : it->string();
    fs::path rest;
    for (++it; it != written.end(); ++it) rest /= *it;
    if (first == name_) {
      candidates.push_back(fs::path(root_) / rest);
    } else if (allow_outside_) {
      candidates.push_back(fs::path(root_).parent_path() / first / rest);
      candidates.push_back(written);
    } else {
      r.error = Exists(written)
                    ? fmt::format("`{}` is outside the project `{}`; pass --allow-outside-project to read it", text,
                                  root_)
                    : fmt::format("it names the workspace project `{}`, which is not here (this project is `{}`)",
                                  first, name_);
      return r;
    }
  } else {
    candidates.push_back(fs::path(from_dir) / written);
    candidates.push_back(fs::path(root_) / written);
    if (kind == Kind::Asset) candidates.push_back(fs::path(root_) / "assets" / written);
  }
  std::string outside;
  std::vector<std::string> looked;
  for (const fs::path& c : candidates) {
    fs::path normal = c.lexically_normal();
    if (std::find(looked.begin(), looked.end(), normal.string()) != looked.end()) continue;
    looked.push_back(normal.string());
    if (!Exists(normal)) continue;
    if (allow_outside_ || Contains(normal.string())) {
      r.path = normal.string();
      return r;
    }
    if (outside.empty()) outside = Canon(normal).string();
  }
  if (!outside.empty()) {
    r.error = fmt::format("it is `{}`, outside the project `{}`; pass --allow-outside-project to read it", outside,
                          root_);
  } else {
    r.error = "no such file";
    r.looked = fmt::format("looked for `{}`", fmt::join(looked, "`, `"));
  }
  return r;
}

}  // namespace sg

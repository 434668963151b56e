// Where a grammar's imports and assets are looked up, and the fence around
// them. A grammar belongs to a project: a CityEngine-style folder (its rules in
// `rules/`, its assets in `assets/`), given with `--project DIR` or found by
// walking up from the grammar. A grammar from elsewhere (a download, a CI job)
// reads nothing outside its project unless the user says so
// (`--allow-outside-project`): `i("/etc/passwd")` or
// `import "../../../x.cga"` that climbs past the root is an error naming the
// path. docs/language.md "Projects, imports and assets" has the lookup order.
#pragma once

#include <string>
#include <vector>

namespace sg {

struct ProjectOptions {
  // The project folder (`--project DIR`); empty: found from the grammar.
  std::string dir;
  // `--allow-outside-project`: imports and assets may name any file.
  bool allow_outside = false;
};

class Project {
 public:
  // The project of a grammar file: options.dir when given; else the nearest
  // folder at or above the grammar's that has a `.project` file (CityEngine's
  // project marker) or holds the grammar in its `rules/` folder; else the
  // grammar's own folder.
  static Project Of(const std::string& grammar_path, const ProjectOptions& options);
  // The project a checked program recorded (ir::Program::project_root).
  static Project At(const std::string& root, bool allow_outside);

  const std::string& root() const { return root_; }
  // The project's folder name: a workspace path `/Name/rules/x.cga` names it.
  const std::string& name() const { return name_; }
  bool allow_outside() const { return allow_outside_; }

  enum class Kind { Import, Asset };
  struct Resolved {
    // The file to read, when found and allowed.
    std::string path;
    // Otherwise why not: "no such file", or "... outside the project ...".
    std::string error;
    // For "no such file": the places looked in, for a hint.
    std::string looked;
    bool ok() const { return error.empty(); }
  };
  // Resolves a path as written in a file in `from_dir` (an import or an
  // asset path). Relative paths: `from_dir`, then the project root, then
  // (assets) the project's `assets/` folder. A leading `/` is a CityEngine
  // workspace path, `/Project/...`: this project's name maps to its root; any
  // other project (`/ESRI.lib/...`) is a library the workspace may not have,
  // looked up beside the root only when outside reads are allowed, as is a
  // plain absolute path.
  Resolved Resolve(const std::string& from_dir, const std::string& text, Kind kind) const;

  // True when `path` lies inside the root (after resolving `..` and links).
  bool Contains(const std::string& path) const;

 private:
  std::string root_;
  std::string name_;
  bool allow_outside_ = false;
};

}  // namespace sg

// The CGA names the checker knows beyond the IR tables: operations it accepts
// and ignores with a warning, and the annotations it reads. docs/cga-coverage.md
// is generated from these and the IR tables (compiler/check/cga_coverage.h).
#pragma once

#include <set>
#include <string>

namespace sg {

// CGA operations splitgram accepts and ignores with W0307 (no geometric effect).
const std::set<std::string>& IgnoredCgaOperations();
// CGA block operations splitgram approximates with a warning (W0311):
// splitArea as a split by length; the others give the whole shape to their
// first part.
const std::set<std::string>& ApproximatedCgaOperations();

// CGA operations that change no geometry in CityEngine either (reports,
// occlusion labels, tags, the pivot, shading normals): accepted without a
// warning; their arguments are not evaluated.
const std::set<std::string>& NonGeometricCgaOperations();

// Annotations with no meaning for derivation (CityEngine's Inspector reads
// them); accepted without a warning.
const std::set<std::string>& QuietAnnotations();

}  // namespace sg

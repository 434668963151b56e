// The CGA names the checker knows beyond the IR tables: operations it accepts
// and ignores with a warning, and the annotations it reads. docs/cga-coverage.md
// is generated from these and the IR tables (compiler/check/cga_coverage.h).
#pragma once

#include <set>
#include <string>

namespace sg {

// CGA operations splitgram accepts and ignores with W0307 (no geometric effect).
const std::set<std::string>& IgnoredCgaOperations();
// Annotations with no meaning for derivation (CityEngine's Inspector reads
// them); accepted without a warning.
const std::set<std::string>& QuietAnnotations();

}  // namespace sg

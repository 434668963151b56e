// CGA's readStringTable and readFloatTable: a CSV file as a 2-D array. The
// delimiter (comma, semicolon, tab, else runs of spaces) is the one the first
// line has most of; a cell may be quoted ("a, b", "" for a quote); UTF-8 (a
// byte-order mark dropped) or UTF-16 with a byte-order mark; control
// characters become '?'; short rows are padded with "".
#pragma once

#include <memory>
#include <string>

#include "compiler/ir/ir.h"

namespace sg {

// The text of a table file as a rows x columns array of strings, or of
// numbers (nan where a cell is not one). False with `error` on a file that
// is not text.
bool ParseTable(const std::string& bytes, bool numbers, ir::Array& out, std::string& error);

// The table at `path` (already resolved inside the project), read once per
// process and kind; at most 64 MiB.
std::shared_ptr<const ir::Array> ReadTable(const std::string& path, bool numbers, std::string& error);

}  // namespace sg

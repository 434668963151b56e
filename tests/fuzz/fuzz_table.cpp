// Any bytes as a CGA table (readStringTable / readFloatTable's CSV): the
// first byte picks strings (even) or numbers (odd), the rest is the file.
// Parsing must return a rectangular array or an error, never crash or hang.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "runtime/interp/tables.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  sg::ir::Array table;
  std::string error;
  if (sg::ParseTable(bytes, (data[0] & 1) != 0, table, error) &&
      table.items.size() != static_cast<size_t>(table.rows) * table.columns) {
    std::abort();  // not rectangular
  }
  return 0;
}

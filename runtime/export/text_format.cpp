#include "runtime/export/text_format.h"

#include <fmt/compile.h>
#include <fmt/format.h>

namespace sg::text::detail {

char* AppendFloatGeneral(char* p, float x) { return fmt::format_to(p, FMT_COMPILE("{}"), x); }

}  // namespace sg::text::detail

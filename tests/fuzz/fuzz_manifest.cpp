// Any bytes as a library manifest (`splitgram roundtrip --manifest`): the
// first byte picks TOML (odd) or JSON (even), the rest is the text. Parsing
// and checking must return an answer, never crash or hang.
#include <cstddef>
#include <cstdint>
#include <string>

#include "driver/roundtrip.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::string error;
  sg::CheckManifestText(text, (data[0] & 1) != 0, error);
  return 0;
}

// Prints docs/cga-coverage.md; with --check FILE, exits 1 when FILE differs.
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "compiler/check/cga_coverage.h"

int main(int argc, char** argv) {
  std::string md = sg::CgaCoverageMarkdown();
  if (argc == 3 && std::string(argv[1]) == "--check") {
    std::ifstream in(argv[2], std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str() != md) {
      std::cerr << argv[2] << " is stale: regenerate it with `build/tests/sg_cga_coverage > docs/cga-coverage.md`\n";
      return 1;
    }
    return 0;
  }
  std::cout << md;
  return 0;
}

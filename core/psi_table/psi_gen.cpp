// Writes the Psi table of size PreIntegrator::kBuiltPsiSize as the build embeds it in the
// executables (core/psi_table/CMakeLists.txt): PreIntegrator::computePsiTable's floats, in
// the machine's byte order. Usage: photic_psi_gen OUT
#include <cstdio>
#include <vector>

#include "core/transfer_function.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT\n", argv[0]);
    return 2;
  }
  const std::vector<float> table = photic::PreIntegrator::computePsiTable(photic::PreIntegrator::kBuiltPsiSize);
  std::FILE* f = std::fopen(argv[1], "wb");
  if (!f || std::fwrite(table.data(), sizeof(float), table.size(), f) != table.size() || std::fclose(f) != 0) {
    std::fprintf(stderr, "%s: cannot write %s\n", argv[0], argv[1]);
    return 1;
  }
  return 0;
}

// libFuzzer entry point for the Lulu parser (built with -DXPMC_FUZZ=ON and
// clang; run by scripts/fuzz.sh).
#include <cstdio>
#include <cstdlib>

#include "fuzz_oracle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size) {
  const std::string failure =
      xpmc::testing::check_parser_input(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!failure.empty()) {
    std::fprintf(stderr, "fuzz oracle failed: %s\n", failure.c_str());
    std::abort();
  }
  return 0;
}

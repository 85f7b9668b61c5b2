// libFuzzer entry point for one of xpmc's readers, chosen when it is built
// (XPMC_FUZZ_READER, one target each: tests/fuzz/CMakeLists.txt; run by
// scripts/fuzz.sh READER).
#include <cstdio>
#include <cstdlib>

#include "reader_oracle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size) {
  const std::string failure = xpmc::testing::check_reader_input(
      xpmc::testing::Reader::XPMC_FUZZ_READER, std::string_view(reinterpret_cast<const char*>(data), size));
  if (!failure.empty()) {
    std::fprintf(stderr, "fuzz oracle failed: %s\n", failure.c_str());
    std::abort();
  }
  return 0;
}

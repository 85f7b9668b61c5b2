// The xpmc release, as `xpmc --version` prints it and the firmware stamp
// records it: the project's version in CMakeLists.txt.
#pragma once

#ifndef XPMC_VERSION
#error "XPMC_VERSION comes from CMake (cli/CMakeLists.txt)"
#endif

namespace xpmc::cli {

inline constexpr const char* kXpmcVersion = XPMC_VERSION;

}  // namespace xpmc::cli

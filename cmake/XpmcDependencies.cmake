# Every third-party library comes from the system (Debian packages listed in
# scripts/debian-packages.txt), found through its CMake package or pkg-config.
# Nothing is vendored.
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)          # Boost.Graph is header-only
find_package(PkgConfig REQUIRED)
pkg_check_modules(Z3 REQUIRED IMPORTED_TARGET z3)
pkg_check_modules(XXHASH REQUIRED libxxhash)      # explorer/: state hashing, header-only
pkg_check_modules(TOMLPLUSPLUS REQUIRED tomlplusplus)  # kilobot_abstraction/: profile files, header-only
pkg_check_modules(GRAPHVIZ REQUIRED IMPORTED_TARGET libgvc libcgraph)
if(XPMC_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

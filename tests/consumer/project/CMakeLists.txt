# A project outside xpmc that uses the installed package, the way a user would.
cmake_minimum_required(VERSION 3.25)
project(xpmc_consumer LANGUAGES CXX)

find_package(xpmc REQUIRED)
message(STATUS "xpmc_DIR=${xpmc_DIR}")
message(STATUS "xpmc_VERSION=${xpmc_VERSION}")

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE xpmc::model)

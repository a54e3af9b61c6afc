cmake_minimum_required(VERSION 3.20)
project(mmexplore VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MMX_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MMX_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(MMX_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(MMX_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instruments mmx for coverage)" OFF)
option(MMX_UNITY_BUILD "Compile the library's sources in batches (unity build): a third less build time" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(octomap REQUIRED)  # map.bt export (run.write_octomap)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # image decoding for mesh textures

# Warnings and sanitizers per target, never in global flags.
add_library(mmx_options INTERFACE)
target_compile_options(mmx_options INTERFACE -Wall -Wextra)
if(MMX_SANITIZE)
  # Undefined behaviour stops the program, so that a test or fuzz run fails on it.
  target_compile_options(mmx_options INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(mmx_options INTERFACE -fsanitize=address,undefined)
endif()
if(MMX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MMX_FUZZ needs clang (libFuzzer), e.g. CXX=clang++-14")
  endif()
  target_compile_options(mmx_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

# The git revision for `mmexplore --version` and summary.json, worked out at every build
# (scripts/git_revision.cmake), so that it names the tree the binary was built from.
set(MMX_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version.cpp)
add_custom_target(mmx_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DINPUT=${CMAKE_SOURCE_DIR}/src/version.cpp.in -DOUTPUT=${MMX_VERSION_CPP}
          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/scripts/git_revision.cmake
  BYPRODUCTS ${MMX_VERSION_CPP}
  COMMENT "git revision"
  VERBATIM)

# The core library: every module under src/, one target.
file(GLOB_RECURSE MMX_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
add_library(mmx STATIC ${MMX_SOURCES} ${MMX_VERSION_CPP})
add_dependencies(mmx mmx_version)
if(MMX_UNITY_BUILD)
  # Batches of 8 sources share the headers' parsing (Eigen, Embree, yaml-cpp): the library of
  # the sanitizer step built in 54 s instead of 81 s on 2 cores. The generated version file
  # stays on its own (it changes with every commit).
  set_target_properties(mmx PROPERTIES UNITY_BUILD ON)
  set_source_files_properties(${MMX_VERSION_CPP} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
target_include_directories(mmx PUBLIC ${CMAKE_SOURCE_DIR}/include)
# Where the bundled configs/ and scenes/ live, for `mmexplore run` with no arguments.
target_compile_definitions(mmx PRIVATE MMX_DATA_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(mmx
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX Threads::Threads
  PRIVATE mmx_options embree assimp::assimp yaml-cpp nlohmann_json::nlohmann_json PNG::PNG
          PkgConfig::STB octomap)

add_subdirectory(apps)

if(MMX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MMX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

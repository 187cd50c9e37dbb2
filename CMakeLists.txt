cmake_minimum_required(VERSION 3.22)
project(metachron VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
option(METACHRON_NATIVE "Tune for the build machine (-march=native)" OFF)
option(METACHRON_BUILD_SERVER "Build the gRPC daemon and service tests" ON)
# A configuration of its own for the libFuzzer targets (fuzz/, scripts/fuzz.sh): clang, every
# source of ours with ASan + UBSan and the fuzzer's coverage; no tests, benchmarks or clients.
option(METACHRON_FUZZ "Build the libFuzzer targets only (needs clang)" OFF)
# The decks' data, found as everything else finds it (spec/reference_dir.h): $METACHRON_REFERENCE_DIR,
# then scripts/fetch-reference.sh's cache, then ../shared/reference beside the checkout (CI's).
if(DEFINED ENV{METACHRON_REFERENCE_DIR} AND NOT "$ENV{METACHRON_REFERENCE_DIR}" STREQUAL "")
  set(_reference_default "$ENV{METACHRON_REFERENCE_DIR}")
  set(_reference_source "METACHRON_REFERENCE_DIR")
elseif(DEFINED ENV{XDG_CACHE_HOME} AND IS_DIRECTORY "$ENV{XDG_CACHE_HOME}/metachron/reference/crawling")
  set(_reference_default "$ENV{XDG_CACHE_HOME}/metachron/reference")
  set(_reference_source "the fetch script's cache")
elseif(DEFINED ENV{HOME} AND IS_DIRECTORY "$ENV{HOME}/.cache/metachron/reference/crawling")
  set(_reference_default "$ENV{HOME}/.cache/metachron/reference")
  set(_reference_source "the fetch script's cache")
else()
  set(_reference_default "${CMAKE_SOURCE_DIR}/../shared/reference")
  set(_reference_source "beside the checkout")
endif()
set(METACHRON_REFERENCE_DIR "${_reference_default}" CACHE PATH
    "Reference data (LAMMPS decks and trajectories); tests read it, never copy it")
if(IS_DIRECTORY "${METACHRON_REFERENCE_DIR}")
  message(STATUS "metachron: the decks' data for the tests: ${METACHRON_REFERENCE_DIR}")
else()
  message(STATUS "metachron: no decks' data (${METACHRON_REFERENCE_DIR} from ${_reference_source} is not a directory): "
                 "the tests that need it skip; scripts/fetch-reference.sh fetches it")
endif()

add_compile_options(-Wall -Wextra)
# GCC and clang note that a 32-byte SIMD value passed by value changes the ABI without AVX; the
# core's SIMD helpers (core/util/simd.h) are always inlined and never cross an ABI boundary.
add_compile_options(-Wno-psabi)
# No fused multiply-add contraction: the hot loops are compiled twice (baseline and AVX2 with
# FMA, picked at load time) and must give the same bits on every CPU, so that a job resumed or
# rerun on another host matches. GCC contracts by default even in ISO C++ mode.
add_compile_options(-ffp-contract=off)
if(METACHRON_NATIVE)
  add_compile_options(-march=native)
endif()

if(METACHRON_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "METACHRON_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Protobuf REQUIRED)

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(spec)
if(METACHRON_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

find_package(GTest REQUIRED)
enable_testing()
if(METACHRON_BUILD_SERVER)
  add_subdirectory(wire)
endif()
add_subdirectory(clients/cli)
if(METACHRON_BUILD_SERVER)
  add_subdirectory(server)
endif()
add_subdirectory(validation)
add_subdirectory(tests)
add_subdirectory(bench)

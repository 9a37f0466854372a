cmake_minimum_required(VERSION 3.20)
project(texkit VERSION 0.1.0 DESCRIPTION "Texture-asset toolchain" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TEXKIT_BUILD_TESTS "Build the test suite" ON)
option(TEXKIT_BUILD_BENCH "Build the benchmarks (target: bench)" ON)
# Hardening builds (scripts/sanitize.sh, docs/security.md). TEXKIT_SANITIZE compiles
# and links every target with AddressSanitizer + UndefinedBehaviorSanitizer, any UB
# report fatal; TEXKIT_FUZZ (clang only) adds the libFuzzer targets in fuzz/.
option(TEXKIT_SANITIZE "Build everything with ASan + UBSan" OFF)
option(TEXKIT_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(TEXKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

find_package(OpenImageIO CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)
# Debian installs OpenColorIOConfig.cmake directly in /usr/share/cmake.
find_package(OpenColorIO CONFIG REQUIRED HINTS /usr/share/cmake)
find_package(glm CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
# Two Debian 12 packages export include directories that do not exist: OIIO 2.4 lists
# /usr/include/opencv4 without depending on OpenCV, and OCIO's config (installed in
# /usr/share/cmake) computes its prefix as "/" and so exports /include. Drop the
# directories that are not there so a fresh machine configures.
foreach(_target OpenImageIO::OpenImageIO OpenColorIO::OpenColorIO)
  foreach(_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(_dirs ${_target} ${_prop})
    if(_dirs)
      set(_kept)
      foreach(_d ${_dirs})
        if(EXISTS "${_d}")
          list(APPEND _kept "${_d}")
        endif()
      endforeach()
      set_target_properties(${_target} PROPERTIES ${_prop} "${_kept}")
    endif()
  endforeach()
endforeach()
# The codec stage (lib/src/io/): libdeflate compresses EXR/TIFF tiles in parallel,
# libtiff takes them as raw tiles, libspng decodes PNGs and libjpeg-turbo JPEGs without
# OpenImageIO (docs/performance.md, docs/io.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
pkg_check_modules(LIBTIFF REQUIRED IMPORTED_TARGET libtiff-4)
pkg_check_modules(LIBSPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(LIBTURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
# KTX2 Zstandard supercompression (Debian libzstd-dev).
find_path(ZSTD_INCLUDE_DIR zstd.h REQUIRED)
find_library(ZSTD_LIBRARY zstd REQUIRED)
# ASTC encoder/decoder (ARM astc-encoder 4.2, Debian libastcenc-dev).
find_path(ASTCENC_INCLUDE_DIR astcenc.h REQUIRED)
find_library(ASTCENC_LIBRARY astcenc REQUIRED)

set(TEXKIT_WARNINGS -Wall -Wextra)

add_subdirectory(lib)
add_subdirectory(tools)

if(TEXKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TEXKIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TEXKIT_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_subdirectory(fuzz)
endif()
if(TEXKIT_BUILD_BENCH)
  find_package(benchmark CONFIG)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

# ctest runs one GoogleTest binary per test file:
#  - tests/unit/test_*.cpp: the library on tiny hand-made images and analytic
#    invariants (labels: unit);
#  - tests/cli/test_*.cpp: the tools end to end, outputs read back through OIIO,
#    compared with maketx/oiiotool where they should agree, and the bad-input suite
#    (labels: cli). Tool paths come in as TEXGEN_EXE, TEXCONV_EXE, ... defines.
find_package(GTest REQUIRED)
include(GoogleTest)

set(_tool_defs TEXKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TEXKIT_CXX_COMPILER="${CMAKE_CXX_COMPILER}")
set(_tool_targets)
foreach(tool texgen texconv texsample texbench)
  if(TARGET ${tool})
    string(TOUPPER ${tool} _up)
    list(APPEND _tool_defs ${_up}_EXE="$<TARGET_FILE:${tool}>")
    list(APPEND _tool_targets ${tool})
  endif()
endforeach()

# Every test file compiles GoogleTest, and most nlohmann/json and OIIO's headers: they
# are precompiled once, in texkit_test_pch, and every test reuses that header (the tests
# share one set of flags and defines, which reuse requires).
# (An executable, not an OBJECT library: with CMAKE_POSITION_INDEPENDENT_CODE the
# tests compile with -fPIE and a library's objects with -fPIC, and a precompiled header
# is only used with the flags it was made with.)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_pch_stub.cpp "int main() { return 0; }\n")
add_executable(texkit_test_pch ${CMAKE_CURRENT_BINARY_DIR}/test_pch_stub.cpp)
target_include_directories(texkit_test_pch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(texkit_test_pch PRIVATE ${TEXKIT_WARNINGS})
target_compile_definitions(texkit_test_pch PRIVATE ${_tool_defs})
target_link_libraries(texkit_test_pch PRIVATE texkit::texkit GTest::gtest
  OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util nlohmann_json::nlohmann_json)
target_precompile_headers(texkit_test_pch PRIVATE <gtest/gtest.h> <nlohmann/json.hpp>
  <OpenImageIO/imageio.h> <cmath> <filesystem> <fstream> <random> <string> <vector>)

# ctest runs each TEST in its own process. Test files whose tests all read one
# expensive fixture computed once per process run as a single ctest test instead, so
# the fixture is computed once: test_stability (the --quick sweep, about 2 s in Release
# and 11 s under ASan, read by 12 tests) and test_scene_auto (ten reduced charts, five
# scenes at 128^2 and 256^2, about 25 s in Release on the shared machine, read by 30
# tests). A failure still names the TEST in the output.
set(TEXKIT_ONE_PROCESS_TESTS test_stability test_scene_auto)

# Tests of private parts of the library (lib/src headers) link texkit_private, the
# static library of libtexkit's objects (lib/CMakeLists.txt), since libtexkit.so exports
# only the public API; every other test sees only the public headers.
set(TEXKIT_PRIVATE_TESTS test_bc6h test_bc7 test_codec test_compress test_mipmap
  test_native_readers test_shared_library test_exr_core
  test_hdr_reader)
list(APPEND TEXKIT_PRIVATE_TESTS test_filter_kernels)  # core/filter_rows.h

# Tests of the CLIs' shared text syntaxes (tools/common) link texkit_cli.
set(TEXKIT_CLI_SYNTAX_TESTS test_noise_ramp)

# Tests of texbench's engine (tools/texbench/engine) link it; no other test does.
set(TEXKIT_ENGINE_TESTS test_image_metrics test_method_auto test_scene test_scene_auto test_scene_plan test_stability test_cli_texbench_chart test_cli_texbench_plan)

# Tests whose truncated-PNG cases reach OIIO's libpng error path, which leaks a string
# inside Debian's OIIO: under LSan they need the full unwinder (below).
set(TEXKIT_FULL_UNWIND_TESTS test_codec test_io test_native_readers)

function(texkit_add_tests dir label)
  foreach(_name ${ARGN})
    set(_exe ${label}_${_name})
    add_executable(${_exe} ${dir}/${_name}.cpp)
    target_include_directories(${_exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(${_exe} PRIVATE ${TEXKIT_WARNINGS})
    target_compile_definitions(${_exe} PRIVATE ${_tool_defs})
    if(_name IN_LIST TEXKIT_PRIVATE_TESTS)
      target_link_libraries(${_exe} PRIVATE texkit_private)
    else()
      target_link_libraries(${_exe} PRIVATE texkit::texkit)
    endif()
    target_link_libraries(${_exe} PRIVATE GTest::gtest GTest::gtest_main
      OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util nlohmann_json::nlohmann_json)
    if(_name IN_LIST TEXKIT_CLI_SYNTAX_TESTS)
      target_link_libraries(${_exe} PRIVATE texkit_cli)
    endif()
    if(_name IN_LIST TEXKIT_ENGINE_TESTS)
      target_link_libraries(${_exe} PRIVATE texbench_engine)
    endif()
    target_precompile_headers(${_exe} REUSE_FROM texkit_test_pch)
    if(_tool_targets)
      add_dependencies(${_exe} ${_tool_targets})
    endif()
    if(_name IN_LIST TEXKIT_ONE_PROCESS_TESTS)
      add_test(NAME ${label}.${_name} COMMAND ${_exe})
      set_tests_properties(${label}.${_name} PROPERTIES LABELS ${label})
    else()
      set(_props LABELS ${label})
      if(_name IN_LIST TEXKIT_FULL_UNWIND_TESTS)
        # A truncated PNG makes OIIO's libpng error path leak a string (inside Debian's
        # OIIO): LSan needs the full unwinder to see the OIIO frames that fuzz/lsan.supp
        # suppresses (as the image fuzz targets do, fuzz/run_fuzz.sh).
        list(APPEND _props ENVIRONMENT_MODIFICATION
          "ASAN_OPTIONS=string_append::fast_unwind_on_malloc=0")
      endif()
      gtest_discover_tests(${_exe} TEST_PREFIX "${label}." DISCOVERY_TIMEOUT 60
        PROPERTIES ${_props})
    endif()
  endforeach()
endfunction()

texkit_add_tests(unit unit
  test_ao
  test_batch
  test_astc
  test_auto_format
  test_bc6h
  test_bc7
  test_codec
  test_color
  test_compress
  test_compress_containers
  test_containers
  test_core
  test_envmap
  test_exr_core
  test_prefilter
  test_filter
  test_filter_kernels
  test_hdr_reader
  test_image_metrics
  test_io
  test_method_auto
  test_mipmap
  test_native_readers
  test_noise
  test_noise_ramp
  test_normalmap
  test_ripmap
  test_sampler
  test_sat
  test_scene
  test_scene_auto
  test_scene_plan
  test_shared_library
  test_stability
  test_texture_output)
# The block-format container test decompresses KTX2 Zstandard levels itself.
target_link_libraries(unit_test_compress_containers PRIVATE ${ZSTD_LIBRARY})
target_link_libraries(unit_test_ripmap PRIVATE OpenEXR::OpenEXR)  # Imf::globalThreadCount
# test_scene_auto's 256^2 charts (about 5 minutes under the sanitizers) run in the
# Release suite only.
if(TEXKIT_SANITIZE)
  target_compile_definitions(unit_test_scene_auto PRIVATE TEXKIT_SANITIZED_BUILD=1)
endif()
texkit_add_tests(cli cli
  test_cli_astc
  test_cli_badinput_catalogue
  test_cli_batch
  test_cli_compress
  test_cli_containers
  test_cli_diskfull
  test_cli_interrupt
  test_cli_io_contract
  test_cli_json_contract
  test_cli_mipmap
  test_cli_noise
  test_cli_normal
  test_cli_oiio_module
  test_cli_scripting
  test_cli_texbench_chart
  test_cli_texbench_encode
  test_cli_texbench_plan
  test_cli_texbench_prefilter
  test_cli_texbench_stability
  test_cli_texconv
  test_cli_texsample)
# ktx-parse (npm), the independent KTX2 reader of the block-format test, is installed
# into the build tree on first use (the test skips when npm cannot fetch it).
target_compile_definitions(cli_test_cli_compress PRIVATE
  TEXKIT_NPM_DIR="${CMAKE_BINARY_DIR}/npm")
target_compile_definitions(cli_test_cli_astc PRIVATE
  TEXKIT_NPM_DIR="${CMAKE_BINARY_DIR}/npm")

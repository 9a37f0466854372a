# Thin CLIs over libtexkit. tools/common holds the shared flag, exit-code, JSON and
# progress helpers; texgen's subcommands register themselves (texgen/subcommand.h).
# Source lists are explicit.
#
# Build time: CLI11 (header-only in Debian) and nlohmann/json cost 10-20 s per
# translation unit, more than the code itself, so the targets with several sources
# precompile them once (TEXKIT_CLI_PCH_HEADERS). texgen's subcommands are an OBJECT
# library so that fuzz_cli_args links the same objects instead of compiling them again
# (an OBJECT library, not a static one: the subcommands register themselves from static
# initialisers, which a linker would drop from an archive).
set(TEXKIT_CLI_PCH_HEADERS <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <filesystem>
  <string> <vector>)

add_library(texkit_cli STATIC
  common/cli.cpp
  common/format_choice.cpp
  common/height_scale.cpp
  common/limits.cpp
  common/noise_ramp.cpp
  common/sample_query.cpp
  common/spawn.cpp
  common/scripting.cpp
  common/subcommand.cpp)
target_include_directories(texkit_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(texkit_cli PRIVATE ${TEXKIT_WARNINGS})
target_link_libraries(texkit_cli PUBLIC texkit::texkit CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
target_precompile_headers(texkit_cli PRIVATE ${TEXKIT_CLI_PCH_HEADERS})
# The version define is given to cli.cpp alone, compiled without the precompiled
# header so that no macro differs between the header and the command line.
set_source_files_properties(common/cli.cpp PROPERTIES
  COMPILE_DEFINITIONS TEXKIT_CLI_VERSION="${PROJECT_VERSION}"
  SKIP_PRECOMPILE_HEADERS ON)

# texbench's engine: scenes and ray differentials, the reference renderers, image
# metrics, the stability sweep, scene planning and the cairo chart. Only texbench, its
# tests and fuzz_scene link it; libtexkit itself never links cairo.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_library(texbench_engine STATIC
  texbench/engine/bench_chart.cpp
  texbench/engine/bench_encode.cpp
  texbench/engine/bench_prefilter.cpp
  texbench/engine/image_metrics.cpp
  texbench/engine/scene.cpp
  texbench/engine/scene_plan.cpp
  texbench/engine/stability.cpp)
target_include_directories(texbench_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/texbench)
target_compile_options(texbench_engine PRIVATE ${TEXKIT_WARNINGS})
target_link_libraries(texbench_engine PUBLIC texkit::texkit
  PRIVATE texkit_cli nlohmann_json::nlohmann_json PkgConfig::CAIRO)

# texconv's command line, shared by the texconv program and texgen batch's in-process
# runner (texconv jobs of a manifest).
add_library(texconv_app OBJECT texconv/texconv_app.cpp)
target_compile_options(texconv_app PRIVATE ${TEXKIT_WARNINGS})
target_include_directories(texconv_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/texconv)
target_link_libraries(texconv_app PUBLIC texkit_cli)
target_precompile_headers(texconv_app PRIVATE ${TEXKIT_CLI_PCH_HEADERS})

add_library(texgen_commands OBJECT
  texgen/batch_runners.cpp
  texgen/cmd_ao.cpp
  texgen/cmd_batch.cpp
  texgen/cmd_brdf_lut.cpp
  texgen/cmd_mipmap.cpp
  texgen/cmd_noise.cpp
  texgen/cmd_normal.cpp
  texgen/cmd_ripmap.cpp
  texgen/cmd_sat.cpp)
target_compile_options(texgen_commands PRIVATE ${TEXKIT_WARNINGS})
target_include_directories(texgen_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/texgen)
# batch_runners.cpp runs texconv jobs through texconv_app: whoever links
# texgen_commands links texconv_app too (object libraries' objects do not pass on).
target_link_libraries(texgen_commands PUBLIC texkit_cli)
target_include_directories(texgen_commands PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/texconv)
target_precompile_headers(texgen_commands PRIVATE ${TEXKIT_CLI_PCH_HEADERS})


set(TEXGEN_SOURCES texgen/main.cpp)
set(TEXCONV_SOURCES texconv/main.cpp)
set(TEXSAMPLE_SOURCES texsample/main.cpp)
set(TEXBENCH_SOURCES texbench/main.cpp texbench/cmd_chart.cpp texbench/cmd_encode.cpp texbench/cmd_plan.cpp
  texbench/cmd_stability.cpp texbench/cmd_prefilter.cpp)
foreach(tool texgen texconv texsample texbench)
  string(TOUPPER ${tool} _up)
  set(_src ${${_up}_SOURCES})
  add_executable(${tool} ${_src})
  target_compile_options(${tool} PRIVATE ${TEXKIT_WARNINGS})
  target_link_libraries(${tool} PRIVATE texkit_cli)
  list(LENGTH _src _n)
  if(_n GREATER 2)
    target_precompile_headers(${tool} PRIVATE ${TEXKIT_CLI_PCH_HEADERS})
  endif()
  set_target_properties(${tool} PROPERTIES
    INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
target_link_libraries(texgen PRIVATE texgen_commands texconv_app)
target_link_libraries(texconv PRIVATE texconv_app)
target_link_libraries(texbench PRIVATE texbench_engine)

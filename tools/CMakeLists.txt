# Thin CLIs over libtexkit. tools/common holds the shared flag, exit-code, JSON and
# progress helpers. Each tool folder is built if it exists; every .cpp in it is part
# of the tool (texgen subcommands register themselves, see texgen/subcommand.h).
#
# Build time: CLI11 (header-only in Debian) and nlohmann/json cost 10-20 s per
# translation unit, more than the code itself, so the targets with several sources
# precompile them once (TEXKIT_CLI_PCH_HEADERS). texgen's subcommands are an OBJECT
# library so that fuzz_cli_args links the same objects instead of compiling them again
# (an OBJECT library, not a static one: the subcommands register themselves from static
# initialisers, which a linker would drop from an archive).
set(TEXKIT_CLI_PCH_HEADERS <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <filesystem>
  <string> <vector>)

file(GLOB TEXKIT_CLI_SOURCES CONFIGURE_DEPENDS common/*.cpp)
add_library(texkit_cli STATIC ${TEXKIT_CLI_SOURCES})
target_include_directories(texkit_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(texkit_cli PRIVATE ${TEXKIT_WARNINGS})
target_link_libraries(texkit_cli PUBLIC texkit::texkit CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
target_precompile_headers(texkit_cli PRIVATE ${TEXKIT_CLI_PCH_HEADERS})
# The version define is given to cli.cpp alone, compiled without the precompiled
# header so that no macro differs between the header and the command line.
set_source_files_properties(common/cli.cpp PROPERTIES
  COMPILE_DEFINITIONS TEXKIT_CLI_VERSION="${PROJECT_VERSION}"
  SKIP_PRECOMPILE_HEADERS ON)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/texgen/main.cpp)
  file(GLOB _cmds CONFIGURE_DEPENDS texgen/cmd_*.cpp)
  add_library(texgen_commands OBJECT ${_cmds})
  target_compile_options(texgen_commands PRIVATE ${TEXKIT_WARNINGS})
  target_include_directories(texgen_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/texgen)
  target_link_libraries(texgen_commands PUBLIC texkit_cli)
  target_precompile_headers(texgen_commands PRIVATE ${TEXKIT_CLI_PCH_HEADERS})
endif()

foreach(tool texgen texconv texsample texbench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool})
    file(GLOB _src CONFIGURE_DEPENDS ${tool}/*.cpp)
    if(tool STREQUAL "texgen")
      list(FILTER _src EXCLUDE REGEX "/cmd_[^/]*\\.cpp$")
    endif()
    if(NOT _src)
      continue()
    endif()
    add_executable(${tool} ${_src})
    target_compile_options(${tool} PRIVATE ${TEXKIT_WARNINGS})
    target_link_libraries(${tool} PRIVATE texkit_cli)
    if(tool STREQUAL "texgen")
      target_link_libraries(${tool} PRIVATE texgen_commands)
    endif()
    list(LENGTH _src _n)
    if(_n GREATER 2)
      target_precompile_headers(${tool} PRIVATE ${TEXKIT_CLI_PCH_HEADERS})
    endif()
    set_target_properties(${tool} PROPERTIES
      INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

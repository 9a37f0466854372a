# libFuzzer targets (TEXKIT_FUZZ=ON, clang only; docs/security.md). Each fuzz_*.cpp is
# one executable, fuzz_NAME, with its seed corpus in tests/corpus/NAME/. Usually built
# together with TEXKIT_SANITIZE=ON (scripts/sanitize.sh) so a finding is a report, not
# silent corruption. libtexkit and the CLI helpers get coverage instrumentation
# (-fsanitize=fuzzer-no-link) so the fuzzer can steer through our parsing code;
# OpenImageIO and the codec libraries come from Debian and are not instrumented.
foreach(_t texkit texkit_cli)
  target_compile_options(${_t} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

file(GLOB _fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
# The texgen subcommands (not its main) for the argument-parsing target.
file(GLOB _texgen_cmds CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/texgen/cmd_*.cpp)
set(TEXKIT_FUZZ_TARGETS)
foreach(src ${_fuzz_sources})
  get_filename_component(_name ${src} NAME_WE)
  set(_extra)
  if(_name STREQUAL "fuzz_cli_args")
    set(_extra ${_texgen_cmds})
  endif()
  add_executable(${_name} ${src} ${_extra})
  target_compile_options(${_name} PRIVATE ${TEXKIT_WARNINGS} -fsanitize=fuzzer-no-link)
  target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/tools
    ${PROJECT_SOURCE_DIR}/tools/texgen)
  target_link_libraries(${_name} PRIVATE texkit::texkit texkit_cli)
  list(APPEND TEXKIT_FUZZ_TARGETS ${_name})
endforeach()
add_custom_target(fuzz DEPENDS ${TEXKIT_FUZZ_TARGETS})

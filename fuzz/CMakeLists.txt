# libFuzzer targets (TEXKIT_FUZZ=ON, clang only; docs/security.md). Each fuzz_*.cpp is
# one executable, fuzz_NAME, with its seed corpus in tests/corpus/NAME/. Usually built
# together with TEXKIT_SANITIZE=ON (scripts/sanitize.sh) so a finding is a report, not
# silent corruption. libtexkit and the CLI helpers get coverage instrumentation
# (-fsanitize=fuzzer-no-link) so the fuzzer can steer through our parsing code;
# OpenImageIO and the codec libraries come from Debian and are not instrumented.
# texkit_oiio (the runtime-loaded OpenImageIO module, lib/src/io/oiio_module.h) too:
# every image the fuzzers feed that only OIIO reads goes through it.
foreach(_t texkit_objects texkit_oiio texkit_cli texgen_commands texbench_engine)
  target_compile_options(${_t} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

set(TEXKIT_FUZZ_TARGETS)
foreach(_name fuzz_cli_args fuzz_image_read fuzz_manifest fuzz_query_line fuzz_scene
    fuzz_texture_files)
  add_executable(${_name} ${_name}.cpp)
  target_compile_options(${_name} PRIVATE ${TEXKIT_WARNINGS} -fsanitize=fuzzer-no-link)
  target_link_options(${_name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/tools
    ${PROJECT_SOURCE_DIR}/tools/texgen)
  target_link_libraries(${_name} PRIVATE texkit::texkit texkit_cli)
  if(_name STREQUAL "fuzz_cli_args")
    # The texgen subcommands (the same objects as texgen's, not its main).
    target_link_libraries(${_name} PRIVATE texgen_commands)
  elseif(_name STREQUAL "fuzz_scene")
    target_link_libraries(${_name} PRIVATE texbench_engine)
  endif()
  list(APPEND TEXKIT_FUZZ_TARGETS ${_name})
endforeach()
add_custom_target(fuzz DEPENDS ${TEXKIT_FUZZ_TARGETS})

# Every target is also a ctest test, fuzz.NAME (label "fuzz"): its seed corpus, then
# TEXKIT_FUZZ_SECONDS of mutation (fuzz/run_fuzz.sh). The suite's short run; 60 s per
# target is the documented full run (scripts/sanitize.sh FUZZ_SECONDS=60).
set(TEXKIT_FUZZ_SECONDS 20 CACHE STRING "Seconds of mutation per fuzz target in ctest")
foreach(_name ${TEXKIT_FUZZ_TARGETS})
  string(REGEX REPLACE "^fuzz_" "" _short ${_name})
  add_test(NAME fuzz.${_name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:${_name}>
      ${TEXKIT_FUZZ_SECONDS} ${PROJECT_SOURCE_DIR}/tests/corpus/${_short}
      ${CMAKE_CURRENT_BINARY_DIR}/corpus/${_short} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  math(EXPR _timeout "${TEXKIT_FUZZ_SECONDS} * 3 + 120")
  set_tests_properties(fuzz.${_name} PROPERTIES LABELS fuzz TIMEOUT ${_timeout})
endforeach()

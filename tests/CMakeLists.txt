# ctest runs one GoogleTest binary per test file:
#  - tests/unit/test_*.cpp: the library on tiny hand-made images and analytic
#    invariants (labels: unit);
#  - tests/cli/test_*.cpp: the tools end to end, outputs read back through OIIO,
#    compared with maketx/oiiotool where they should agree, and the bad-input suite
#    (labels: cli). Tool paths come in as TEXGEN_EXE, TEXCONV_EXE, ... defines.
find_package(GTest REQUIRED)
include(GoogleTest)

set(_tool_defs TEXKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set(_tool_targets)
foreach(tool texgen texconv texsample texbench)
  if(TARGET ${tool})
    string(TOUPPER ${tool} _up)
    list(APPEND _tool_defs ${_up}_EXE="$<TARGET_FILE:${tool}>")
    list(APPEND _tool_targets ${tool})
  endif()
endforeach()

function(texkit_add_test_dir dir label)
  file(GLOB _sources CONFIGURE_DEPENDS ${dir}/test_*.cpp)
  foreach(src ${_sources})
    get_filename_component(_name ${src} NAME_WE)
    set(_exe ${label}_${_name})
    add_executable(${_exe} ${src})
    target_include_directories(${_exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
      ${PROJECT_SOURCE_DIR}/lib/src)
    target_compile_options(${_exe} PRIVATE ${TEXKIT_WARNINGS})
    target_compile_definitions(${_exe} PRIVATE ${_tool_defs})
    target_link_libraries(${_exe} PRIVATE texkit::texkit GTest::gtest GTest::gtest_main
      OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
    if(_tool_targets)
      add_dependencies(${_exe} ${_tool_targets})
    endif()
    gtest_discover_tests(${_exe} TEST_PREFIX "${label}." DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS ${label})
  endforeach()
endfunction()

texkit_add_test_dir(unit unit)
texkit_add_test_dir(cli cli)

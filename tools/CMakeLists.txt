# Thin CLIs over libtexkit. tools/common holds the shared flag, exit-code, JSON and
# progress helpers. Each tool folder is built if it exists; every .cpp in it is part
# of the tool (texgen subcommands register themselves, see texgen/subcommand.h).
file(GLOB TEXKIT_CLI_SOURCES CONFIGURE_DEPENDS common/*.cpp)
add_library(texkit_cli STATIC ${TEXKIT_CLI_SOURCES})
target_include_directories(texkit_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(texkit_cli PRIVATE ${TEXKIT_WARNINGS})
target_compile_definitions(texkit_cli PRIVATE TEXKIT_CLI_VERSION="${PROJECT_VERSION}")
target_link_libraries(texkit_cli PUBLIC texkit::texkit CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)

foreach(tool texgen texconv texsample texbench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool})
    file(GLOB _src CONFIGURE_DEPENDS ${tool}/*.cpp)
    if(NOT _src)
      continue()
    endif()
    add_executable(${tool} ${_src})
    target_compile_options(${tool} PRIVATE ${TEXKIT_WARNINGS})
    target_link_libraries(${tool} PRIVATE texkit_cli)
    set_target_properties(${tool} PROPERTIES
      INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

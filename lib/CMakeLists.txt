# libtexkit: all the maths and I/O. One .cpp per operation family in src/; only
# src/io/ includes OpenImageIO / OpenEXR / OpenColorIO.
file(GLOB TEXKIT_SOURCES CONFIGURE_DEPENDS src/*.cpp src/io/*.cpp)
# cairo draws texbench's chart (src/bench_chart.cpp) as SVG and PNG.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_library(texkit SHARED ${TEXKIT_SOURCES})
add_library(texkit::texkit ALIAS texkit)
set_target_properties(texkit PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET default)
target_include_directories(texkit
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${XXHASH_INCLUDE_DIR})
target_compile_options(texkit PRIVATE ${TEXKIT_WARNINGS})
target_compile_definitions(texkit PRIVATE TEXKIT_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(texkit
  PRIVATE OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util
          OpenEXR::OpenEXR Imath::Imath OpenColorIO::OpenColorIO
          TBB::tbb glm::glm nlohmann_json::nlohmann_json ${XXHASH_LIBRARY}
          PkgConfig::CAIRO)
# A sanitizer build of libtexkit needs the sanitizer runtime in every program that
# links it: the exported target says so, so an installed instrumented texkit (the
# CMake asset-step test in scripts/sanitize.sh) links in a consumer built with the same
# compiler.
if(TEXKIT_SANITIZE)
  target_link_options(texkit INTERFACE -fsanitize=address,undefined)
endif()

install(TARGETS texkit EXPORT texkitTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/texkit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT texkitTargets NAMESPACE texkit::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texkit)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/texkitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/texkitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texkit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/texkitConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/texkitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/texkitConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/texkitTextures.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/texkit)

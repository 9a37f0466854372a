# libtexkit: the maths, grouped by family (one folder each in src/ and include/texkit/),
# and the file I/O at the edge. Only src/io/ includes OpenImageIO / OpenEXR /
# OpenColorIO; src/jobs/ holds the file-to-file jobs (read, call a family, write).
# The tools' own engines (texbench's charts, scenes and sweeps) live in tools/, not here.
set(TEXKIT_SOURCES
  src/compress/astc.cpp
  src/compress/bc1.cpp
  src/compress/bc4.cpp
  src/compress/bc6h.cpp
  src/compress/bc7.cpp
  src/compress/encode_image.cpp
  src/compress/level_error.cpp
  src/core/color.cpp
  src/core/exec.cpp
  src/core/filter.cpp
  src/core/image.cpp
  src/core/result.cpp
  src/core/version.cpp
  src/core/wrap.cpp
  src/mip/mip_stream.cpp
  src/mip/mipmap.cpp
  src/mip/ripmap.cpp
  src/mip/sat.cpp
  src/sample/lookup.cpp
  src/sample/method_select.cpp
  src/sample/sampler.cpp
  src/envmap/envmap_direct.cpp
  src/envmap/envmap_layout.cpp
  src/envmap/envmap_resample.cpp
  src/envmap/prefilter.cpp
  src/normal/ambient_occlusion.cpp
  src/normal/normalmap.cpp
  src/noise/noise.cpp
  src/noise/noise_grid.cpp
  src/noise/noise_output.cpp
  src/io/container_formats.cpp
  src/io/deflate.cpp
  src/io/dds_writer.cpp
  src/io/envmap_io.cpp
  src/io/exr_mip_writer.cpp
  src/io/image_io.cpp
  src/io/interrupt.cpp
  src/io/ktx2_writer.cpp
  src/io/ocio_color.cpp
  src/io/png_reader.cpp
  src/io/texture_files.cpp
  src/io/tiff_tile_writer.cpp
  src/jobs/batch.cpp
  src/jobs/container_texture.cpp
  src/jobs/env_conversion.cpp
  src/jobs/input.cpp
  src/jobs/envmap_prefilter.cpp
  src/jobs/make_texture.cpp
  src/jobs/normalmap_file.cpp
  src/jobs/texture_files.cpp)
# The sources compile once, into texkit_objects; libtexkit.so is made of them and
# exports only the public API (hidden visibility by default, texkit/core/export.h).
# Tests of private parts (lib/src headers) link texkit_private instead: a static
# library of the same objects, in which hidden symbols link like any other.
set(TEXKIT_PRIVATE_DEPS OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util
  OpenEXR::OpenEXR OpenEXR::OpenEXRCore Imath::Imath OpenColorIO::OpenColorIO TBB::tbb
  glm::glm nlohmann_json::nlohmann_json ${XXHASH_LIBRARY} ${ZSTD_LIBRARY} ${ASTCENC_LIBRARY}
  PkgConfig::LIBDEFLATE PkgConfig::LIBTIFF PkgConfig::LIBSPNG)
add_library(texkit_objects OBJECT ${TEXKIT_SOURCES})
set_target_properties(texkit_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
configure_file(include/texkit/version.h.in
  ${CMAKE_CURRENT_BINARY_DIR}/include/texkit/version.h @ONLY)
target_include_directories(texkit_objects
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${XXHASH_INCLUDE_DIR} ${ZSTD_INCLUDE_DIR}
  ${ASTCENC_INCLUDE_DIR})
target_compile_options(texkit_objects PRIVATE ${TEXKIT_WARNINGS})
target_link_libraries(texkit_objects PRIVATE ${TEXKIT_PRIVATE_DEPS})

add_library(texkit SHARED $<TARGET_OBJECTS:texkit_objects>)
add_library(texkit::texkit ALIAS texkit)
set_target_properties(texkit PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(texkit
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(texkit PRIVATE ${TEXKIT_PRIVATE_DEPS})

add_library(texkit_private STATIC EXCLUDE_FROM_ALL $<TARGET_OBJECTS:texkit_objects>)
target_include_directories(texkit_private
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include
         ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(texkit_private PUBLIC ${TEXKIT_PRIVATE_DEPS})
# A sanitizer build of libtexkit needs the sanitizer runtime in every program that
# links it: the exported target says so, so an installed instrumented texkit (the
# CMake asset-step test in scripts/sanitize.sh) links in a consumer built with the same
# compiler.
if(TEXKIT_SANITIZE)
  target_link_options(texkit INTERFACE -fsanitize=address,undefined)
  target_link_options(texkit_private INTERFACE -fsanitize=address,undefined)
endif()

install(TARGETS texkit EXPORT texkitTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/texkit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/texkit/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/texkit)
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

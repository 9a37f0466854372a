# libtexkit: the maths, grouped by family (one folder each in src/ and include/texkit/),
# and the file I/O at the edge. Only src/io/ includes OpenImageIO / OpenEXR /
# OpenColorIO; src/jobs/ holds the file-to-file jobs (read, call a family, write).
# The tools' own engines (texbench's charts, scenes and sweeps) live in tools/, not here.
set(TEXKIT_SOURCES
  src/compress/astc.cpp
  src/compress/auto_format.cpp
  src/compress/bc1.cpp
  src/compress/bc4.cpp
  src/compress/bc6h.cpp
  src/compress/bc7.cpp
  src/compress/encode_image.cpp
  src/compress/level_error.cpp
  src/core/color.cpp
  src/core/exec.cpp
  src/core/filter.cpp
  src/core/filter_rows.cpp
  src/core/image.cpp
  src/core/pixel_stats.cpp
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
  src/envmap/prefilter_reference.cpp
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
  src/io/exr_core.cpp
  src/io/image_io.cpp
  src/io/interrupt.cpp
  src/io/jpeg_reader.cpp
  src/io/ktx2_writer.cpp
  src/io/native_readers.cpp
  src/io/exr_reader.cpp
  src/io/hdr_reader.cpp
  src/io/module_loader.cpp
  src/io/ocio_bridge.cpp
  src/io/oiio_loader.cpp
  src/io/png_reader.cpp
  src/io/texture_files.cpp
  src/io/texture_output.cpp
  src/io/header_update.cpp
  src/io/tiff_api.cpp
  src/io/shared_library.cpp
  src/io/jpeg_api.cpp
  src/io/astc_api.cpp
  src/io/tiff_tile_writer.cpp
  src/jobs/batch.cpp
  src/jobs/container_texture.cpp
  src/jobs/env_conversion.cpp
  src/jobs/input.cpp
  src/jobs/input_detect.cpp
  src/jobs/envmap_prefilter.cpp
  src/jobs/make_texture.cpp
  src/jobs/noise_file.cpp
  src/jobs/normal_files.cpp
  src/jobs/texture_files.cpp)
# The sources compile once, into texkit_objects; libtexkit.so is made of them and
# exports only the public API (hidden visibility by default, texkit/core/export.h).
# Tests of private parts (lib/src headers) link texkit_private instead: a static
# library of the same objects, in which hidden symbols link like any other.
# OpenImageIO is not among them: it is linked by the module texkit_oiio only (below);
# nor OpenColorIO: the module texkit_ocio.
# OpenEXR through its Core C API (src/io/exr_core.h), but for the rip-map files
# (src/io/texture_files.cpp): OpenEXR 3.1.5's Core API cannot index RIPMAP chunks.
set(TEXKIT_PRIVATE_DEPS OpenEXR::OpenEXR OpenEXR::OpenEXRCore Imath::Imath TBB::tbb
  glm::glm nlohmann_json::nlohmann_json ${XXHASH_LIBRARY} ${ZSTD_LIBRARY}
  PkgConfig::LIBDEFLATE PkgConfig::LIBSPNG
  ${CMAKE_DL_LIBS})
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
# The row kernels' scalar, SSE2 and AVX2 paths are bit-identical only without FMA
# contraction (src/core/filter_rows.cpp).
set_source_files_properties(src/core/filter_rows.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(texkit_objects PRIVATE ${TEXKIT_PRIVATE_DEPS})
# libtiff is dlopen()ed on the first TIFF output (src/io/tiff_api.h), not linked: only
# its headers, and its soname (libtiff.so.6 on Debian 12, from libtiff-4's major 4.5+).
target_include_directories(texkit_objects PRIVATE ${LIBTIFF_INCLUDE_DIRS})
target_compile_definitions(texkit_objects PRIVATE TEXKIT_LIBTIFF_SONAME="libtiff.so.6")
# libturbojpeg (the native JPEG reader, src/io/jpeg_api.h) and libastcenc (ASTC,
# src/io/astc_api.h) likewise: dlopen()ed on first use, headers only, Debian 12 sonames.
target_include_directories(texkit_objects PRIVATE ${LIBTURBOJPEG_INCLUDE_DIRS})
target_compile_definitions(texkit_objects PRIVATE
  TEXKIT_TURBOJPEG_SONAME="libturbojpeg.so.0" TEXKIT_ASTCENC_SONAME="libastcenc.so.3d")
# The build tree's module, the loader's last resort (src/io/oiio_loader.h): programs
# linking the static texkit_private have no libtexkit.so to find it next to.
target_compile_definitions(texkit_objects PRIVATE
  TEXKIT_OIIO_MODULE_BUILD_PATH="$<TARGET_FILE:texkit_oiio>"
  TEXKIT_OCIO_MODULE_BUILD_PATH="$<TARGET_FILE:texkit_ocio>")

# texkit_oiio: every OpenImageIO call, in a module libtexkit dlopen()s on the first
# file that needs OIIO (src/io/oiio_module.h). Debian's OIIO pulls ~260 shared
# libraries (~0.3 s and ~130 MiB per process start); the common formats never load it.
# It links OIIO and nothing of texkit (one header of plain data and abstract classes),
# sits next to libtexkit.so in the build tree and in LIBDIR/texkit/ when installed.
add_library(texkit_oiio MODULE src/io/oiio_module.cpp)
target_include_directories(texkit_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(texkit_oiio PRIVATE ${TEXKIT_WARNINGS})
target_link_libraries(texkit_oiio PRIVATE OpenImageIO::OpenImageIO
  OpenImageIO::OpenImageIO_Util)
set_target_properties(texkit_oiio PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# texkit_ocio: every OpenColorIO call (src/io/ocio_module.h), dlopen()ed on the first
# conversion to or from a colour space of an $OCIO config; OCIO, yaml-cpp, expat and
# pystring cost every process ~4 ms of start-up, and the built-in spaces need none of
# them. Found like texkit_oiio (src/io/module_loader.h).
add_library(texkit_ocio MODULE src/io/ocio_module.cpp)
target_include_directories(texkit_ocio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(texkit_ocio PRIVATE ${TEXKIT_WARNINGS})
target_link_libraries(texkit_ocio PRIVATE OpenColorIO::OpenColorIO)
set_target_properties(texkit_ocio PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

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
add_dependencies(texkit texkit_oiio texkit_ocio)

add_library(texkit_private STATIC EXCLUDE_FROM_ALL $<TARGET_OBJECTS:texkit_objects>)
target_include_directories(texkit_private
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include
         ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(texkit_private PUBLIC ${TEXKIT_PRIVATE_DEPS})
add_dependencies(texkit_private texkit_oiio texkit_ocio)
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
install(TARGETS texkit_oiio texkit_ocio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/texkit)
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

# A project that uses an installed texkit: its textures are built by texkit_add_textures,
# one build step each, and a small program links texkit::texkit.
#
#   cmake -S . -B build -G Ninja -DCMAKE_PREFIX_PATH=/path/to/texkit/prefix
#   cmake --build build          # builds build/textures/*.exr, *.png and texkit_info
cmake_minimum_required(VERSION 3.20)
project(texkit_asset_step LANGUAGES CXX)

find_package(texkit 0.1 REQUIRED)

# Options are part of each step's command: changing one rebuilds those textures only.
set(ALBEDO_FILTER "box" CACHE STRING "Mip filter for the albedo textures")

texkit_add_textures(TARGET albedo_textures
  OUTPUT_DIR textures
  MODE mipmap
  SOURCES textures/brick.png textures/grass.png textures/sky.png
  OPTIONS --filter ${ALBEDO_FILTER} --wrap repeat
  OUTPUT_VARIABLE albedo_outputs)

texkit_add_textures(TARGET normal_textures
  OUTPUT_DIR textures
  MODE normal
  SOURCES textures/bumps.png
  OUTPUT_EXTENSION _n.png
  OPTIONS --height-scale 4 --wrap repeat)

add_executable(texkit_info main.cpp)
target_compile_features(texkit_info PRIVATE cxx_std_20)
target_link_libraries(texkit_info PRIVATE texkit::texkit)
add_dependencies(texkit_info albedo_textures normal_textures)

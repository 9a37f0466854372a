# Benchmarks live apart from the tests: `cmake --build build --target bench` builds
# every bench/bench_*.cpp (Google Benchmark) and runs them one after the other.
# bench/*.sh are the cross-tool comparisons (maketx, vips, libnoise...), run by hand;
# docs/performance.md records what they measured.
file(GLOB _bench_sources CONFIGURE_DEPENDS bench_*.cpp)
set(_bench_cmds)
foreach(src ${_bench_sources})
  get_filename_component(_name ${src} NAME_WE)
  add_executable(${_name} EXCLUDE_FROM_ALL ${src})
  target_compile_options(${_name} PRIVATE ${TEXKIT_WARNINGS})
  # texkit_private: benchmarks time private kernels too (lib/src headers), which
  # libtexkit.so does not export.
  target_link_libraries(${_name} PRIVATE texkit_private benchmark::benchmark)
  list(APPEND _bench_cmds COMMAND ${_name})
  list(APPEND _bench_targets ${_name})
endforeach()
if(_bench_targets)
  add_custom_target(bench ${_bench_cmds} DEPENDS ${_bench_targets}
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR} USES_TERMINAL
    COMMENT "Running texkit benchmarks")
endif()
# The analytic environment and its error measure for bench/compare_envmap.sh.
add_executable(envmap_truth EXCLUDE_FROM_ALL envmap_truth.cpp)
target_compile_options(envmap_truth PRIVATE ${TEXKIT_WARNINGS})
target_link_libraries(envmap_truth PRIVATE texkit)

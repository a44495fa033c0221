# Google Benchmark executables, one per bench/<name>.cpp, built into build/bench/<name>.
#
# kf_add_benchmark(NAME <name> DEPS <kf_ libraries...>)
#   A benchmark added here needs only a call below; its source is bench/<name>.cpp. Run e.g.
#   build/bench/bench_io --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
function(kf_add_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_NAME}.cpp)
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} kf_test_support benchmark::benchmark)
  kf_set_compiler_options(${ARG_NAME})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

kf_add_benchmark(NAME bench_io DEPS kf_io)
kf_add_benchmark(NAME bench_map DEPS kf_io kf_backend_cpu kf_tracking kf_pipeline)
kf_add_benchmark(NAME bench_pipeline DEPS kf_io kf_pipeline)
if(TARGET kf_backend_opencl)
  kf_add_benchmark(NAME bench_opencl DEPS kf_io kf_backend kf_backend_opencl kf_tracking kf_pipeline)
endif()

# A bench/<name>.cpp not registered above is an error, so none is silently left unbuilt.
file(GLOB kf_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${kf_bench_sources})
  get_filename_component(name ${source} NAME_WE)
  if(name STREQUAL "bench_opencl" AND NOT TARGET kf_backend_opencl)
    continue()  # a build without the OpenCL backend (-DKF_WITH_OPENCL=OFF)
  endif()
  if(NOT TARGET ${name})
    message(FATAL_ERROR "bench/${name}.cpp has no kf_add_benchmark(NAME ${name} DEPS ...) call")
  endif()
endforeach()

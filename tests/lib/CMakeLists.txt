# Helpers shared by the tests and the benchmarks: temporary folders, the SIMD targets to run,
# analytic depth of simple scenes, and the fr1/xyz frames of the bit-for-bit checks and of the
# stage benchmarks. Headers are included by their names ("test_util.hpp", ...).
add_library(kf_test_support STATIC fr1_frames.cpp)
target_include_directories(kf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kf_test_support PUBLIC kf_io kf_pipeline kf_backend_cpu)
kf_set_compiler_options(kf_test_support)

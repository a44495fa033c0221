# The CPU reference backend: the shared/ math one element at a time, and its Highway lane forms
# for every SIMD target (docs/architecture.md).
file(GLOB kf_backend_cpu_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(kf_backend_cpu STATIC ${kf_backend_cpu_sources})
target_link_libraries(kf_backend_cpu PUBLIC kf_backend)
kf_set_compiler_options(kf_backend_cpu)
# As kf_backend: the same bits as the OpenCL kernels and the scalar reference.
target_compile_options(kf_backend_cpu PRIVATE -ffp-contract=off)

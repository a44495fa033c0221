# kf_backend: what every backend shares (the stage interfaces, the range image, point-map
# normals); kf_backend_cpu (cpu/): the CPU reference backend; kf_backend_opencl (opencl/).
file(GLOB kf_backend_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(kf_backend STATIC ${kf_backend_sources})
target_include_directories(kf_backend PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(kf_backend PUBLIC kf_core kf_map TBB::tbb)
kf_set_compiler_options(kf_backend)
# No fused multiply-add contraction: the OpenCL kernels compile the same shared/ math with
# FP_CONTRACT OFF, and parity tests compare the two bit for bit where they can.
target_compile_options(kf_backend PRIVATE -ffp-contract=off)

add_subdirectory(cpu)
if(KF_WITH_OPENCL)
  add_subdirectory(opencl)
endif()

# The OpenCL backend. Kernel sources (.cl) and the shared/ headers they include are embedded
# into the library at build time (cmake/embed_files.cmake).
file(GLOB kf_cl_kernels CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.h)
file(GLOB kf_shared_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/knobfusion/shared/*.h)
file(GLOB kf_opencl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/knobs/*.cpp)
add_library(kf_backend_opencl STATIC ${kf_opencl_sources})
kf_embed_files(kf_backend_opencl FUNCTION embedded_sources ROOT ${PROJECT_SOURCE_DIR}/src FILES ${kf_cl_kernels}
               ${kf_shared_headers})
# The knob spaces, one declarative file per kernel (knobs/spaces/*.json), embedded likewise.
file(GLOB kf_knob_spaces CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/knobs/spaces/*.json)
kf_embed_files(kf_backend_opencl FUNCTION embedded_knob_spaces ROOT ${PROJECT_SOURCE_DIR}/src
               FILES ${kf_knob_spaces})
target_include_directories(kf_backend_opencl PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(kf_backend_opencl PUBLIC kf_backend kf_tracking OpenCL::OpenCL nlohmann_json::nlohmann_json fmt::fmt)
kf_set_compiler_options(kf_backend_opencl)
target_compile_options(kf_backend_opencl PRIVATE -ffp-contract=off)

file(GLOB kf_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/knobfusion/*.cpp)
add_executable(knobfusion ${kf_cli_sources})
target_link_libraries(knobfusion PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json kf_core)
target_link_libraries(knobfusion PRIVATE kf_io kf_synth kf_eval kf_map kf_backend kf_backend_cpu
                                         kf_tracking kf_pipeline kf_server)
if(KF_WITH_OPENCL)  # the one optional part (-DKF_WITH_OPENCL=OFF)
  target_link_libraries(knobfusion PRIVATE kf_backend_opencl)
  target_compile_definitions(knobfusion PRIVATE KF_HAVE_OPENCL=1)
endif()
kf_set_compiler_options(knobfusion)
target_compile_definitions(knobfusion PRIVATE KF_PYTHON="${KF_PYTHON}" KF_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")
# The binary sits at the top of the build folder: build/knobfusion.
set_target_properties(knobfusion PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

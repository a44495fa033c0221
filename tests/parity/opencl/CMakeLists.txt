if(TARGET kf_backend_opencl)
  # One process per kernel: the device, its program cache and the reference maps are shared by
# all of that kernel's knob sets.
kf_add_gtest(NAME test_opencl_parity DEPS kf_backend_opencl kf_pipeline kf_tracking LABELS parity
             SUITES FusionParity FusionVectorParity FusionColourParity RaycastParity CombinedParity CombinedSplatForms IcpParity)
  target_include_directories(test_opencl_parity PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/map)
endif()

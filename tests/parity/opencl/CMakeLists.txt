if(TARGET kf_backend_opencl)
  # One process per kernel (the long sweeps in four): the device, its program cache and the
  # reference maps are shared by the knob sets of a process.
kf_add_gtest(NAME test_opencl_parity DEPS kf_backend_opencl kf_pipeline kf_tracking LABELS parity
             SUITES FusionVectorParity FusionColourParity CombinedSplatForms ParityCoverage KnobDefines KnobSpaceSources
             SHARDED_SUITES FusionParity RaycastParity CombinedParity IcpParity)
endif()

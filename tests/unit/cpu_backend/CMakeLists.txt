kf_add_gtest(NAME test_cpu_backend DEPS kf_backend_cpu kf_io kf_pipeline kf_tracking)
# The reference loops must compile the shared/ math exactly as kf_backend_cpu does.
target_compile_options(test_cpu_backend PRIVATE -ffp-contract=off)

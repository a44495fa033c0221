kf_add_gtest(NAME test_cpu_backend DEPS kf_backend kf_io kf_pipeline kf_tracking)
# The reference loops must compile the shared/ math exactly as kf_backend does.
target_compile_options(test_cpu_backend PRIVATE -ffp-contract=off)

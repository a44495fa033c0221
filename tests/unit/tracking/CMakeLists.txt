kf_add_gtest(NAME test_tracking DEPS kf_tracking kf_backend_cpu)

kf_add_gtest(NAME test_map DEPS kf_map kf_backend_cpu)

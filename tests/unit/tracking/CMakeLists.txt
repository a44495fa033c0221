kf_add_gtest(NAME test_tracking DEPS kf_tracking)

kf_add_gtest(NAME test_slam_integration DEPS kf_pipeline LABELS integration)

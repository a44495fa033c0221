kf_add_module(NAME kf_core DEPS Eigen3::Eigen fmt::fmt hwy::hwy)
target_compile_definitions(kf_core PRIVATE KF_DEFAULT_DATA_DIR="${KF_DEFAULT_DATA_DIR}")

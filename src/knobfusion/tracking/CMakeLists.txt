kf_add_module(NAME kf_tracking DEPS kf_core kf_backend TBB::tbb)
target_compile_options(kf_tracking PRIVATE -ffp-contract=off)
# GCC keeps a loop with float comparisons scalar while comparisons may raise FP exceptions
# (-ftrapping-math, its default; nothing here reads the exception flags, and the results are
# the same): without it the intensity pyramid's per-pixel loops vectorize.
set_source_files_properties(intensity_pyramid.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

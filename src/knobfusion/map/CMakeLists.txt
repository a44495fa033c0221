find_package(ZLIB REQUIRED)  # the map file's CRC-32
kf_add_module(NAME kf_map DEPS kf_core TBB::tbb ZLIB::ZLIB)
# No fused multiply-add contraction: the allocation's band segments have the same bits in every
# SIMD target's lanes and in the scalar code (band_segments.hpp), on x86-64 and aarch64 alike.
target_compile_options(kf_map PRIVATE -ffp-contract=off)

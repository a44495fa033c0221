# Cross-compiling for 64-bit ARM Linux on a Debian x86-64 machine (scripts/test_aarch64.sh):
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake
# Needs Debian's g++-aarch64-linux-gnu, the arm64 (multiarch) -dev packages of the dependencies
# (dpkg --add-architecture arm64; apt-get install libfmt-dev:arm64 ...) and qemu-user, through
# which CMake runs what it built (try_run, gtest_discover_tests, ctest).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# The cross toolchain's own root (its libc, libstdc++), then the multiarch tree where the :arm64
# packages put their libraries (/usr/lib/aarch64-linux-gnu, with CMake configs under cmake/ and
# pkg-config files under pkgconfig/). Headers are shared: the cross g++ already searches
# /usr/include/aarch64-linux-gnu and /usr/include.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
# Programs (pkg-config, python) are the build machine's; libraries, headers and packages are
# looked for in the target roots first and then in the host prefixes, where only the
# lib/aarch64-linux-gnu folders (CMAKE_LIBRARY_ARCHITECTURE) hold ARM libraries: the amd64 ones
# in lib/x86_64-linux-gnu are never searched.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# pkg-config (libdeflate, cpp-httplib) reads only the arm64 .pc files and arch-independent ones.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Run target binaries through user-mode QEMU (qemu-user's qemu-aarch64, else qemu-user-static's;
# -DKF_QEMU_AARCH64=PATH picks another). Its -L root is where the ARM dynamic loader is taken
# from, and the loader must be the one of the libc it loads: the :arm64 -dev packages bring
# Debian's multiarch libc6:arm64 (/lib/ld-linux-aarch64.so.1, /lib/aarch64-linux-gnu/libc.so.6),
# and the libraries found through its ld.so.cache resolve there, so then the root is / . With
# -L /usr/aarch64-linux-gnu instead, the cross toolchain's older ld.so (2.36-8cross1) would run
# against that newer libc.so.6 (2.36-9+debXuY), and knobfusion hung inside ld.so when TBB
# dlopen()s libtbbmalloc. The toolchain root is the fallback where libc6:arm64 is not installed.
if(NOT KF_QEMU_AARCH64)
  if(EXISTS /usr/bin/qemu-aarch64 OR NOT EXISTS /usr/bin/qemu-aarch64-static)
    set(KF_QEMU_AARCH64 qemu-aarch64)
  else()
    set(KF_QEMU_AARCH64 qemu-aarch64-static)
  endif()
endif()
if(NOT KF_QEMU_LD_PREFIX)
  if(EXISTS /lib/ld-linux-aarch64.so.1)
    set(KF_QEMU_LD_PREFIX /)
  else()
    set(KF_QEMU_LD_PREFIX /usr/aarch64-linux-gnu)
  endif()
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR "${KF_QEMU_AARCH64};-L;${KF_QEMU_LD_PREFIX}")

# Script mode (cmake -DROOT=<src dir> -P): fails when a C or C++ file under ROOT uses x86 vector
# intrinsics. The CPU backend's lane code is written once with Highway for every target
# (core/simd_target.hpp); a second, target-specific copy is the defect this test catches.
file(GLOB_RECURSE sources ${ROOT}/*.cpp ${ROOT}/*.hpp ${ROOT}/*.h)
set(offenders "")
foreach(path ${sources})
  file(STRINGS ${path} hits REGEX "_mm(256|512)?_[a-z0-9_]+\\(|#include <(imm|x86|zmm|smm|emm|pmm|tmm|nmm)intrin\\.h>")
  if(hits)
    list(APPEND offenders "${path}: ${hits}")
  endif()
endforeach()
if(offenders)
  string(REPLACE ";" "\n" text "${offenders}")
  message(FATAL_ERROR "x86 intrinsics outside Highway:\n${text}")
endif()
list(LENGTH sources n)
message(STATUS "no x86 intrinsics in ${n} files under ${ROOT}")

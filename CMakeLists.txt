cmake_minimum_required(VERSION 3.22)
project(knobfusion VERSION 0.1.0 LANGUAGES C CXX)

option(KF_WITH_OPENCL "Build the OpenCL backend" ON)
option(KF_NATIVE "Compile everything for the build machine's CPU (-march=native), not one binary for all" OFF)
option(KF_WERROR "Treat warnings as errors" ON)
option(KF_BUILD_TESTS "Build the tests" ON)
option(KF_BUILD_BENCH "Build the benchmarks" ON)
set(KF_WITH_OPENNI2 AUTO CACHE STRING "OpenNI2 live cameras: AUTO (when libopenni2-dev is installed), ON, OFF")
option(KF_WITH_PYTHON_MODULE "Build the Python module knobfusion._core (needs nanobind)" OFF)
if(SKBUILD)  # pip install . (scikit-build-core): the module is what the wheel is for
  set(KF_WITH_PYTHON_MODULE ON)
endif()
if(KF_WITH_PYTHON_MODULE)  # its static libraries end up in a shared object
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/CompilerOptions.cmake)
include(cmake/Dependencies.cmake)
include(cmake/Module.cmake)

# Where tests and benchmarks look for ../shared/data unless KF_DATA_DIR overrides it at run time.
set(KF_PYTHON "${PROJECT_BINARY_DIR}/venv/bin/python" CACHE FILEPATH "Python with the packages of pyproject.toml installed (scripts/setup_python.sh)")
set(KF_DEFAULT_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared reference data")

# Every module is required: a missing one is a configure error, never a silently smaller build.
foreach(module core io camera synth eval map backend tracking pipeline server)
  add_subdirectory(src/knobfusion/${module})
endforeach()
add_subdirectory(apps)
if(KF_WITH_PYTHON_MODULE)
  add_subdirectory(python)
endif()

if(KF_BUILD_TESTS OR KF_BUILD_BENCH)
  add_subdirectory(tests/lib)  # helpers the tests and the benchmarks share
endif()
if(KF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KF_BUILD_BENCH)
  add_subdirectory(bench)
endif()

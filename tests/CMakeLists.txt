include(GoogleTest)

# kf_add_gtest(NAME <exe> DEPS <libs...> [LABELS <labels...>] [SUITES <suites...>])
# One test executable per folder: all .cpp files of the calling folder. Each gtest case becomes
# one CTest test, or with SUITES one CTest test per named suite pattern (one process for many
# cases that share expensive fixtures, e.g. a device and a fused map).
function(kf_add_gtest)
  cmake_parse_arguments(ARG "" "NAME" "DEPS;LABELS;SUITES;SHARDED_SUITES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(${ARG_NAME} ${sources})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} kf_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(${ARG_NAME} PRIVATE
    KF_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}" KF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  kf_set_compiler_options(${ARG_NAME})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(ARG_SUITES OR ARG_SHARDED_SUITES)
    foreach(suite ${ARG_SUITES})
      add_test(NAME ${ARG_NAME}.${suite} COMMAND ${ARG_NAME} --gtest_filter=*${suite}*)
      set_tests_properties(${ARG_NAME}.${suite} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 1500)
    endforeach()
    # A long suite split into 4 processes (GoogleTest's sharding: every 4th test each), so that
    # ctest -j runs its parts on all cores instead of one.
    foreach(suite ${ARG_SHARDED_SUITES})
      foreach(shard RANGE 3)
        set(test_name ${ARG_NAME}.${suite}.shard${shard})
        add_test(NAME ${test_name} COMMAND ${ARG_NAME} --gtest_filter=*${suite}*)
        set_tests_properties(${test_name} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 1500
          ENVIRONMENT "GTEST_TOTAL_SHARDS=4;GTEST_SHARD_INDEX=${shard}")
      endforeach()
    endforeach()
  else()
    gtest_discover_tests(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# KF_TEST_DIRS: only these test folders, relative to tests/ (e.g. "unit/core;unit/map"), so that
# a build for another machine (scripts/test_aarch64.sh) registers only the tests it builds and
# runs; empty (the default): every unit, parity and integration folder and the Python tests.
set(KF_TEST_DIRS "" CACHE STRING "Test folders to add, relative to tests/ (empty: all)")
if(KF_TEST_DIRS)
  set(kf_test_dirs)
  foreach(dir ${KF_TEST_DIRS})
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
      message(FATAL_ERROR "KF_TEST_DIRS: no tests/${dir}/CMakeLists.txt")
    endif()
    list(APPEND kf_test_dirs ${CMAKE_CURRENT_SOURCE_DIR}/${dir})
  endforeach()
else()
  file(GLOB kf_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/* ${CMAKE_CURRENT_SOURCE_DIR}/parity/* ${CMAKE_CURRENT_SOURCE_DIR}/integration/*)
endif()
foreach(dir ${kf_test_dirs})
  if(IS_DIRECTORY ${dir})  # (the glob lists files too)
    if(NOT EXISTS ${dir}/CMakeLists.txt)
      message(FATAL_ERROR "${dir} has no CMakeLists.txt: its tests would not be built")
    endif()
    add_subdirectory(${dir})
  endif()
endforeach()
if(NOT KF_TEST_DIRS)
  add_subdirectory(python)
endif()

# The GPU check script on this machine's OpenCL device (PoCL here: its fallback), briefly, so
# that the script a device machine runs is known to work (bench/device/gpu_check.sh).
if(KF_WITH_OPENCL AND NOT KF_TEST_DIRS)
  add_test(NAME gpu_check_script
           COMMAND bash ${PROJECT_SOURCE_DIR}/bench/device/gpu_check.sh ${PROJECT_BINARY_DIR}/gpu_check)
  set_tests_properties(gpu_check_script PROPERTIES LABELS integration TIMEOUT 600
    ENVIRONMENT "KF_BUILD=${PROJECT_BINARY_DIR};KF_GPU_FRAMES=10;KF_GPU_PARITY_S=45;KF_GPU_SHARDS=32")
endif()

add_test(NAME no_x86_intrinsics_in_src
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/src -P ${CMAKE_CURRENT_SOURCE_DIR}/no_intrinsics.cmake)
set_tests_properties(no_x86_intrinsics_in_src PROPERTIES LABELS unit)

# knobfusion._core, the Python module (nanobind), built into build/python/knobfusion/ so that
# PYTHONPATH=python:build/python imports the package from the source tree with it; `pip install .`
# (scikit-build-core, pyproject.toml) installs it into the wheel's knobfusion/.
if(NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE ${KF_PYTHON})
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND ${Python_EXECUTABLE} -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE nanobind_missing)
if(nanobind_missing)
  message(FATAL_ERROR "KF_WITH_PYTHON_MODULE: ${Python_EXECUTABLE} has no nanobind "
                      "(bash scripts/setup_python.sh installs it)")
endif()
find_package(nanobind CONFIG REQUIRED)

file(GLOB kf_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
nanobind_add_module(_core NB_STATIC ${kf_python_sources})
target_link_libraries(_core PRIVATE kf_pipeline kf_eval kf_io nlohmann_json::nlohmann_json fmt::fmt)
if(KF_WITH_OPENCL)
  target_link_libraries(_core PRIVATE kf_backend_opencl)
  target_compile_definitions(_core PRIVATE KF_HAVE_OPENCL=1)
endif()
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/knobfusion)
install(TARGETS _core LIBRARY DESTINATION knobfusion COMPONENT python)
# Type stubs of the module (nanobind's stubgen), beside it and in the wheel.
nanobind_add_stub(_core_stub MODULE knobfusion._core
                  OUTPUT ${PROJECT_BINARY_DIR}/python/knobfusion/_core.pyi
                  PYTHON_PATH ${PROJECT_SOURCE_DIR}/python ${PROJECT_BINARY_DIR}/python
                  DEPENDS _core)
install(FILES ${PROJECT_BINARY_DIR}/python/knobfusion/_core.pyi DESTINATION knobfusion
        COMPONENT python)

# One CTest test per tests/python/test_*.py, run with the venv's pytest. The tests find the
# binary through KF_BINARY and the Python package through PYTHONPATH (the sources, and the
# build's python/ for the compiled knobfusion._core).
file(GLOB kf_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file ${kf_python_tests})
  get_filename_component(test_name ${test_file} NAME_WE)
  if(test_name MATCHES "^test_core_" AND NOT TARGET _core)
    continue()  # the Python API's tests need the compiled module (KF_WITH_PYTHON_MODULE)
  endif()
  add_test(NAME python.${test_name}
    COMMAND ${KF_PYTHON} -m pytest -q -p no:cacheprovider ${test_file}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python.${test_name} PROPERTIES
    LABELS python
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${PROJECT_BINARY_DIR}/python;KF_BINARY=${PROJECT_BINARY_DIR}/knobfusion")
endforeach()

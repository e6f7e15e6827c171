# The Python module (python/) against the `cfid identify` CLI. Without pybind11 the module is
# not built and the test says so (77: skipped).
if(TARGET cfid_python)
  cfid_script_test(python_test_identify COMMAND ${CFID_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_identify.py
                   TIMEOUT 120 LABELS process)
  set_tests_properties(python_test_identify PROPERTIES
    ENVIRONMENT "${CFID_TEST_ENV};PYTHONPATH=${CMAKE_BINARY_DIR}/python")
else()
  add_test(NAME python_test_identify COMMAND sh -c
           "echo 'SKIPPED: python_test_identify: the cfid Python module is not built (no pybind11: apt-get install pybind11-dev python3-numpy)'; exit 77")
  set_tests_properties(python_test_identify PROPERTIES SKIP_RETURN_CODE 77 LABELS process)
endif()

# The `cfid` Python module (pybind11 from Debian's pybind11-dev; numpy at run time): built
# into build/python/ when pybind11 is there, else left out with a message (its test then
# reports itself skipped).
# Debian's interpreter, which pybind11-dev and python3-numpy are for (not one of a PATH's
# version managers), unless -DPython_EXECUTABLE says otherwise.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python COMPONENTS Interpreter Development)
if(Python_Development_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT pybind11_FOUND)
  message(STATUS "cfid python: no pybind11 or no Python headers (apt-get install pybind11-dev "
                 "python3-dev python3-numpy): the Python module is not built")
  return()
endif()
pybind11_add_module(cfid_python cfid_module.cc)
set_target_properties(cfid_python PROPERTIES OUTPUT_NAME cfid
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(cfid_python PRIVATE cfid_offline cfid_planner_export cfid_plan cfid_model)
# The interpreter the module is built for, for its test.
set(CFID_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "")

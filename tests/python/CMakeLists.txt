# The pytest suite of the Python module, one ctest test per file, run with the interpreter the
# module was built for and the module found through PYTHONPATH=build/python.
file(GLOB HEXFLOW_PYTEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(f ${HEXFLOW_PYTEST_FILES})
  get_filename_component(name ${f} NAME_WE)
  add_test(NAME python_${name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${f}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_${name} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${HEXFLOW_PYTHON_DIR};HEXFLOW_EXE=$<TARGET_FILE:hexflow>;HEXFLOW_DATA=${PROJECT_SOURCE_DIR}/data;PYTHONDONTWRITEBYTECODE=1"
    LABELS python)
endforeach()

# The Python module's pytest suite: one ctest per test file (python.test_*),
# run by Debian's python3 with plugins off, so that whatever pytest plugins a
# machine has installed are never loaded.
if(NOT TARGET softik_python)
  return()
endif()
set(python_tests test_data test_models test_train test_rigs test_examples test_install)
foreach(name ${python_tests})
  add_test(NAME python.${name}
    COMMAND ${SOFTIK_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python.${name} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTEST_DISABLE_PLUGIN_AUTOLOAD=1;SOFTIK_EXE=$<TARGET_FILE:softik>;SOFTIK_SOURCE_DIR=${PROJECT_SOURCE_DIR};SOFTIK_BINARY_DIR=${PROJECT_BINARY_DIR};MPLBACKEND=Agg"
    TIMEOUT 600)
endforeach()

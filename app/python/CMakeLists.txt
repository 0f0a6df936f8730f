# The Python module: `import softik` from the build tree's python/ folder
# (PYTHONPATH=build/release/python) or, installed, from Debian's python3
# (lib/python3/dist-packages under the prefix). The package softik/ holds the
# pure-Python layer (__init__.py) and the extension _softik built here.
if(SOFTIK_SANITIZE)
  # An ASan-instrumented extension cannot load into an uninstrumented python3.
  message(STATUS "Python module not built: SOFTIK_SANITIZE is on")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter, whose numpy the module is built against (a pyenv
  # python3 first on PATH has none).
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python module not built: needs pybind11, Python 3 (interpreter, development) "
                 "and numpy (scripts/setup installs them)")
  return()
endif()

# The interpreter the module is built for; tests/python runs pytest with it.
set(SOFTIK_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "Python 3 of the softik module")

set(SOFTIK_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the Python package softik, relative to the prefix")

pybind11_add_module(softik_python MODULE NO_EXTRAS
  module.cc bind_data.cc bind_models.cc bind_rigs.cc)
set_target_properties(softik_python PROPERTIES OUTPUT_NAME _softik
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/softik)
target_link_libraries(softik_python PRIVATE softik_app_train softik::studies softik::core
  softik::models softik::solvers softik::calibration softik::hw nlohmann_json::nlohmann_json)
softik_target_defaults(softik_python)

# The pure-Python layer, copied beside the extension at every build.
set(py_sources __init__.py)
set(py_outputs)
foreach(f ${py_sources})
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/softik/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/softik/${f}
            ${PROJECT_BINARY_DIR}/python/softik/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/softik/${f} VERBATIM)
  list(APPEND py_outputs ${PROJECT_BINARY_DIR}/python/softik/${f})
endforeach()
add_custom_target(softik_python_package ALL DEPENDS ${py_outputs})
add_dependencies(softik_python softik_python_package)

install(TARGETS softik_python LIBRARY DESTINATION ${SOFTIK_PYTHON_INSTALL_DIR}/softik)
install(FILES ${py_outputs} DESTINATION ${SOFTIK_PYTHON_INSTALL_DIR}/softik)

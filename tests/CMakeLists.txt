# One GoogleTest executable per library folder; each folder's CMakeLists
# declares it with softik_test().
add_library(softik_testing INTERFACE)
target_include_directories(softik_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(dir core models solvers calibration hw hw_real chip studies beyond app acceptance python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# cmake --install gives a package that find_package(softik) finds.
add_test(NAME install.find_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})

# scripts/setup names every package the build uses (scripts/check-deps), and
# the list before libnlopt-cxx-dev was added fails the check.
add_test(NAME setup.check_deps
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/setup/check_deps_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})

# One GoogleTest executable per library folder; each folder's CMakeLists
# declares it with softik_test().
add_library(softik_testing INTERFACE)
target_include_directories(softik_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(dir core models solvers calibration hw studies app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

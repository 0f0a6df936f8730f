# The Debian package (scripts/package: cpack -G DEB in the build tree).
# Depends come from the installed ELF files (dpkg-shlibdeps) plus the
# programs softik runs; Recommends are the -dev packages that own the
# configuration files find_package(softik) looks up (dpkg -S), so that a
# consumer project builds after installing them.

# softik(1), made from the executable's --help texts.
set(softik_man ${PROJECT_BINARY_DIR}/man/softik.1)
add_custom_command(OUTPUT ${softik_man}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/man
  COMMAND ${CMAKE_COMMAND} -DSOFTIK=$<TARGET_FILE:softik> -DOUT=${softik_man}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/make_manpage.cmake
  DEPENDS softik ${PROJECT_SOURCE_DIR}/cmake/make_manpage.cmake
  COMMENT "softik(1) from --help" VERBATIM)
add_custom_target(softik_man ALL DEPENDS ${softik_man})
install(FILES ${softik_man} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

set(recommends "")
foreach(cfg Eigen3_DIR Ceres_DIR NLopt_DIR OpenCV_DIR nlohmann_json_DIR)
  if(${cfg})
    file(GLOB files "${${cfg}}/*Config.cmake" "${${cfg}}/*-config.cmake")
    list(GET files 0 f)
    execute_process(COMMAND dpkg-query -S "${f}" OUTPUT_VARIABLE owner ERROR_QUIET
                    RESULT_VARIABLE rc)
    if(rc EQUAL 0)
      string(REGEX REPLACE ":.*" "" owner "${owner}")
      list(APPEND recommends ${owner})
    endif()
  endif()
endforeach()
# nlopt.hpp, the C++ header the installed headers may reach through NLopt's target.
execute_process(COMMAND dpkg-query -S /usr/include/nlopt.hpp OUTPUT_VARIABLE owner
                ERROR_QUIET RESULT_VARIABLE rc)
if(rc EQUAL 0)
  string(REGEX REPLACE ":.*" "" owner "${owner}")
  list(APPEND recommends ${owner})
endif()
list(REMOVE_DUPLICATES recommends)
list(JOIN recommends ", " recommends)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME softik)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "softik maintainers <softik@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION "softik calibrates the constant-curvature model of a
three-chamber pneumatic soft actuator, trains BP networks for its inverse
kinematics, compares them with NLopt forward-model inversions, and drives
a simulated or real rig. Includes the C++ headers and CMake package files
(find_package(softik)).")
set(CPACK_PACKAGE_FILE_NAME softik_${PROJECT_VERSION}_amd64)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "gnuplot-nox${SOFTIK_DEB_EXTRA_DEPENDS}")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "${recommends}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_OUTPUT_FILE_PREFIX ${PROJECT_BINARY_DIR}/../package)
include(CPack)

# Run at every build (target softik_version_info): writes OUT (version_info.h)
# with VERSION and the git revision of SOURCE_DIR's HEAD, touching the file
# only when its contents change, so a new commit recompiles core/version.cc
# and nothing else.
#   cmake -DSOURCE_DIR=... -DOUT=... -DVERSION=... -DTEMPLATE=... -P GitRevision.cmake
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE rev
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR rev STREQUAL "")
  set(rev "unknown")
endif()
set(PROJECT_VERSION ${VERSION})
set(SOFTIK_GIT_REVISION ${rev})
configure_file(${TEMPLATE} ${OUT} @ONLY)

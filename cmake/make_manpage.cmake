# Writes the softik(1) man page from the executable's own --help texts:
#   cmake -DSOFTIK=path/to/softik -DOUT=softik.1 -DVERSION=x.y.z -P make_manpage.cmake
# The top-level help gives the synopsis; each subcommand's --help follows.
execute_process(COMMAND ${SOFTIK} --help OUTPUT_VARIABLE top RESULT_VARIABLE rc ERROR_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "make_manpage: ${SOFTIK} --help failed (${rc})")
endif()
# Subcommands: the indented first words of the help's "Subcommands:" section.
string(REGEX MATCH "Subcommands:\n(.*)" subs "${top}")
string(REGEX MATCHALL "\n  ([a-z][a-z-]*)" names "\n${CMAKE_MATCH_1}")
function(escape text out)
  string(REPLACE "${SOFTIK}" "softik" text "${text}")
  string(REPLACE "\\" "\\e" text "${text}")
  string(REGEX REPLACE "\n([.'])" "\n\\\\&\\1" text "\n${text}")
  string(SUBSTRING "${text}" 1 -1 text)
  set(${out} "${text}" PARENT_SCOPE)
endfunction()
escape("${top}" top_e)
set(page ".TH SOFTIK 1 \"\" \"softik ${VERSION}\" \"User Commands\"
.SH NAME
softik \\- inverse kinematics of three-chamber pneumatic soft actuators
.SH SYNOPSIS
.B softik
\\fISUBCOMMAND\\fR [\\fIOPTIONS\\fR]
.SH DESCRIPTION
.nf
${top_e}
.fi
")
foreach(n IN LISTS names)
  string(STRIP "${n}" n)
  execute_process(COMMAND ${SOFTIK} ${n} --help OUTPUT_VARIABLE sub RESULT_VARIABLE rc ERROR_QUIET)
  if(rc EQUAL 0 AND NOT sub STREQUAL "")
    escape("${sub}" sub_e)
    string(APPEND page ".SH \"SOFTIK ${n}\"\n.nf\n${sub_e}\n.fi\n")
  endif()
endforeach()
string(APPEND page ".SH FILES
The command line and the file formats: CLI.md and DATA.md of the softik sources.
.SH SEE ALSO
.BR gnuplot (1)
")
file(WRITE ${OUT}.tmp "${page}")
file(RENAME ${OUT}.tmp ${OUT})

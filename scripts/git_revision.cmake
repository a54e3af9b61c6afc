# Writes the git revision into version.cpp at every build (cmake -P, run by the mmx_version
# target), not once at configure time: a build after a commit or an edit must not report the
# revision of the configure. configure_file rewrites the file only when it changes, so an
# unchanged revision rebuilds nothing.
#   cmake -DSOURCE_DIR=... -DINPUT=version.cpp.in -DOUTPUT=version.cpp -DPROJECT_VERSION=... -P
execute_process(
  COMMAND git describe --always --dirty --abbrev=10
  WORKING_DIRECTORY ${SOURCE_DIR}
  OUTPUT_VARIABLE MMX_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MMX_GIT_REVISION)
  set(MMX_GIT_REVISION "unknown")
endif()
configure_file(${INPUT} ${OUTPUT} @ONLY)

# Writes OUTPUT from src/util/version.cpp.in with the checkout's commit (git describe, "+dirty"
# for uncommitted changes). Run by the build every time (target odeatlas_version), so a binary
# never names an older commit than the one it was built from; configure_file leaves OUTPUT
# untouched while the text stays the same, so an unchanged checkout rebuilds nothing.
# Variables: SOURCE_DIR, OUTPUT, PROJECT_VERSION, GIT_EXECUTABLE (may be empty: no git).
set(ODEATLAS_GIT_SUFFIX "")
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --exclude "*"
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE _git OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET RESULT_VARIABLE _git_rc)
  if(_git_rc EQUAL 0 AND _git)
    set(ODEATLAS_GIT_SUFFIX "+${_git}")
  endif()
endif()
configure_file(${SOURCE_DIR}/src/util/version.cpp.in ${OUTPUT} @ONLY)

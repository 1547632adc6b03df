# Writes the version header with the git revision of the tree now: run at
# every build (the target demlab_version), so a binary built after a commit
# names that commit, not the one its build folder was configured at.
# configure_file leaves the header untouched when nothing changed, so an
# unchanged revision recompiles nothing.
# -D SOURCE_DIR, IN, OUT, PROJECT_VERSION
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE DEMLAB_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DEMLAB_GIT_REVISION)
  set(DEMLAB_GIT_REVISION "unknown")
endif()
configure_file(${IN} ${OUT} @ONLY)

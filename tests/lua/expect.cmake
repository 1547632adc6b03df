# Runs one command and checks its exit status and output:
#   cmake -DCMD="prog|arg|arg" -DFAIL=1 -DREGEX="..." [-DEXISTS=file] [-DTHEN="prog|arg"] -P expect.cmake
# FAIL=1: the command must exit non-zero; FAIL=0: it must exit 0. CODE: the
# exact exit status instead (cli/exit_codes.hpp). REGEX must match
# stdout+stderr, NOT_REGEX must not. EXISTS: a file that must exist afterwards; ABSENT: one that
# must not (input refused before any work writes nothing). THEN: a second
# command that must exit 0 (e.g. a check of the run file written).
string(REPLACE "|" ";" cmd "${CMD}")
if(DEFINED ABSENT)
  file(REMOVE "${ABSENT}")  # a file from an earlier run in this build folder is not this run's
endif()
execute_process(COMMAND ${cmd} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
message("${all}")
if(DEFINED CODE)
  if(NOT code STREQUAL "${CODE}")
    message(FATAL_ERROR "expected exit ${CODE}, got ${code}")
  endif()
elseif(FAIL AND code EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit, got 0")
elseif(NOT FAIL AND NOT code EQUAL 0)
  message(FATAL_ERROR "expected exit 0, got ${code}")
endif()
if(DEFINED REGEX AND NOT all MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match: ${REGEX}")
endif()
if(DEFINED EXISTS AND NOT EXISTS "${EXISTS}")
  message(FATAL_ERROR "expected file not written: ${EXISTS}")
endif()
if(DEFINED NOT_REGEX AND all MATCHES "${NOT_REGEX}")
  message(FATAL_ERROR "output matches what it must not: ${NOT_REGEX}")
endif()
if(DEFINED ABSENT AND EXISTS "${ABSENT}")
  message(FATAL_ERROR "a file was written although the input was refused: ${ABSENT}")
endif()
if(DEFINED THEN)
  string(REPLACE "|" ";" then "${THEN}")
  execute_process(COMMAND ${then} RESULT_VARIABLE code2 OUTPUT_VARIABLE out2 ERROR_VARIABLE err2)
  message("${out2}${err2}")
  if(NOT code2 EQUAL 0)
    message(FATAL_ERROR "check command failed (${code2})")
  endif()
endif()

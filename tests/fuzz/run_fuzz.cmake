# One bounded libFuzzer run (tests/fuzz/CMakeLists.txt):
#   cmake -DFUZZER=bin -DNAME=fuzz_x -DSECONDS=20 -DWORK=dir -DSEEDS=dir -DARTIFACTS=dir/ [-DDICT=file] -P run_fuzz.cmake
# Fails on any finding (crash, sanitizer report, leak, timeout, out of memory)
# and names the saved input; prints the number of executions either way.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK} ${ARTIFACTS})
set(dict "")
if(DICT)
  set(dict "-dict=${DICT}")
endif()
execute_process(COMMAND ${FUZZER} -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=2048
                        -print_final_stats=1 -artifact_prefix=${ARTIFACTS} ${dict} ${WORK} ${SEEDS}
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
string(REGEX MATCH "stat::number_of_executed_units: *([0-9]+)" m "${all}")
set(execs "${CMAKE_MATCH_1}")
string(REGEX MATCH "Done ([0-9]+) runs in ([0-9]+) second" m "${all}")
file(GLOB corpus ${WORK}/*)
list(LENGTH corpus ncorpus)
if(NOT code EQUAL 0)
  file(GLOB found ${ARTIFACTS}*)
  message("${all}")
  message(FATAL_ERROR "${NAME}: finding after ${execs} executions (exit ${code}); input saved as: ${found}")
endif()
message("${NAME}: ${execs} executions in ${SECONDS} s, ${ncorpus} new corpus inputs, no finding")

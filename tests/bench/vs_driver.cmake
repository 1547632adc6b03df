# bench/vs/run.py on a tiny problem with every code asked for but the peers
# pointed at binaries that do not exist: demlab's rows are complete, each peer is named as
# skipped, the table is written as Markdown, and the physics columns carry
# real numbers (a settled bed has contacts; the block starts with the file's bonds).
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${PYTHON} ${DRIVER} --demlab ${BIN} --out ${OUT} --codes demlab,demlab2,liggghts,yade
                        --liggghts ${OUT}/no/liggghts --yade ${OUT}/no/yade
                        --packing-particles 300 --block-particles 200 --steps 100 --repeat 1
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run.py failed (${rc}): ${err}")
endif()
if(NOT EXISTS ${OUT}/table.md)
  message(FATAL_ERROR "no ${OUT}/table.md")
endif()
file(READ ${OUT}/table.md md)
foreach(re
    "\\| packing \\| demlab \\| 1 \\| 300 \\| 100 \\| [0-9.e-]+ \\| [1-9][0-9,]* \\| [0-9.e-]+ \\| [0-9.e+-]+ \\|"
    "\\| packing \\| demlab \\| 2 \\| 300 \\| 100 \\|"
    "\\| block \\| demlab \\| 1 \\| 200 \\| 100 \\| [0-9.e-]+ \\| [1-9][0-9,]* \\|"
    "\\| packing \\| liggghts \\| .* skipped .* not found \\(apt-get install"
    "\\| packing \\| yade \\| .* skipped .* not found \\(apt-get install"
    "\\| block \\| yade \\| .* skipped .* not found \\(apt-get install"
    "Load average \\(1 min\\) at start [0-9.]+, at end [0-9.]+"
    "Specimen packing: .*coordination = [0-9.]+")
  if(NOT md MATCHES "${re}")
    message(FATAL_ERROR "table.md does not match ${re}:\n${md}")
  endif()
endforeach()
if(md MATCHES "\\| block \\| liggghts")
  message(FATAL_ERROR "LIGGGHTS has no part in problem (b) but got a row")
endif()
# Every demlab run in runs.jsonl: the bonds demlab made equal the file's.
file(STRINGS ${OUT}/runs.jsonl runs)
set(blocks 0)
foreach(line IN LISTS runs)
  string(JSON problem GET "${line}" problem)
  if(problem STREQUAL "block")
    string(JSON made GET "${line}" bonds_start)
    string(JSON listed GET "${line}" bonds_file)
    if(NOT made EQUAL listed OR made LESS 100)
      message(FATAL_ERROR "block: demlab made ${made} bonds, the file lists ${listed}")
    endif()
    math(EXPR blocks "${blocks} + 1")
  endif()
endforeach()
if(NOT blocks EQUAL 2)
  message(FATAL_ERROR "expected 2 block runs (1 and 2 threads) in runs.jsonl, got ${blocks}")
endif()

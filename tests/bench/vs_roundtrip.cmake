# A specimen file read and written again is byte-identical (17 significant
# digits), for both problems; and the copy is really a parse: a file with a
# changed number copies to a different file.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
foreach(problem packing block)
  execute_process(COMMAND ${BIN} bench --vs prepare --problem ${problem} --particles 150 --out ${OUT}/${problem}.txt
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "prepare ${problem} failed (${rc}): ${out}${err}")
  endif()
  execute_process(COMMAND ${BIN} bench --vs copy --input ${OUT}/${problem}.txt --out ${OUT}/${problem}_copy.txt
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "copy ${problem} failed (${rc}): ${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/${problem}.txt ${OUT}/${problem}_copy.txt
                  RESULT_VARIABLE same)
  if(NOT same EQUAL 0)
    message(FATAL_ERROR "${problem}: the specimen file changed in the round trip")
  endif()
  file(STRINGS ${OUT}/${problem}.txt lines)
  list(FIND lines "particles 150" at)
  if(at LESS 0)
    message(FATAL_ERROR "${problem}: no 'particles 150' line")
  endif()
endforeach()
# The block file carries its bonds: at least one per particle on average.
file(STRINGS ${OUT}/block.txt bonds_line REGEX "^bonds ")
string(REGEX REPLACE "^bonds " "" nbonds "${bonds_line}")
if(nbonds LESS 75)
  message(FATAL_ERROR "block: ${nbonds} bonds for 150 particles, expected a bonded block")
endif()
# Change the first particle's x: the copy must follow it.
file(READ ${OUT}/packing.txt text)
string(REGEX REPLACE "particles 150\n[^ ]+ " "particles 150\n0.00123 " text "${text}")
file(WRITE ${OUT}/changed.txt "${text}")
execute_process(COMMAND ${BIN} bench --vs copy --input ${OUT}/changed.txt --out ${OUT}/changed_copy.txt RESULT_VARIABLE rc)
file(STRINGS ${OUT}/changed_copy.txt first REGEX "^0.00123 ")
if(NOT rc EQUAL 0 OR NOT first)
  message(FATAL_ERROR "the copy did not carry the changed position")
endif()

# bench/vs (the side-by-side benchmark against LIGGGHTS and YADE) without
# the peers and without timing anything: the specimen file round trip, bad
# specimen files named with their line, and the driver on a tiny problem
# with the peers pointed at missing binaries, which must still produce a complete
# table and say that each peer was skipped. Label "bench".
set(BIN $<TARGET_FILE:demlab>)
set(OUT ${CMAKE_CURRENT_BINARY_DIR})
set(HERE ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME bench_vs_roundtrip
         COMMAND ${CMAKE_COMMAND} -DBIN=${BIN} -DOUT=${OUT}/roundtrip -P ${HERE}/vs_roundtrip.cmake)
add_test(NAME bench_vs_bad_file
         COMMAND ${CMAKE_COMMAND} -DBIN=${BIN} -DOUT=${OUT}/bad -P ${HERE}/vs_bad_file.cmake)
set_tests_properties(bench_vs_roundtrip bench_vs_bad_file PROPERTIES LABELS bench TIMEOUT 300)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME bench_vs_driver
           COMMAND ${CMAKE_COMMAND} -DBIN=${BIN} -DPYTHON=${Python3_EXECUTABLE}
                   -DDRIVER=${CMAKE_SOURCE_DIR}/bench/vs/run.py -DOUT=${OUT}/driver -P ${HERE}/vs_driver.cmake)
  set_tests_properties(bench_vs_driver PROPERTIES LABELS bench TIMEOUT 600)
endif()

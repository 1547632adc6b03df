# Determinism (docs/regression.md "Reproducibility"): with the clock pinned by
# SOURCE_DATE_EPOCH, two runs of one protocol, material and seed write
# byte-identical run files, on 1 thread or 2 (--threads); another seed
# writes a different file (so the comparison can fail at all).
#   cmake -DBIN=demlab -DPROTOCOL=p.lua -DOUT=dir -P same_seed.cmake
cmake_minimum_required(VERSION 3.25)  # policies of the build (IN_LIST, ...) in script mode
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

function(run_once file seed threads)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env SOURCE_DATE_EPOCH=1700000000
                          ${BIN} run ${PROTOCOL} --material sandstone_berea --set n=120 --seed ${seed} --out ${file}
                          --threads ${threads}
                          ${ARGN}
                  RESULT_VARIABLE code OUTPUT_QUIET ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "demlab run (seed ${seed}, ${threads} threads) failed (${code}):\n${err}")
  endif()
endfunction()

run_once(${OUT}/a.h5 5 1)
run_once(${OUT}/b.h5 5 2)
run_once(${OUT}/c.h5 6 1)

execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/a.h5 ${OUT}/b.h5 RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "two runs with seed 5 wrote different files: ${OUT}/a.h5 ${OUT}/b.h5")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/a.h5 ${OUT}/c.h5 RESULT_VARIABLE other)
if(other EQUAL 0)
  message(FATAL_ERROR "seeds 5 and 6 wrote identical files: the seed does not reach the run")
endif()
file(SIZE ${OUT}/a.h5 size)
message("seed 5 twice (1 and 2 threads): identical, ${size} bytes; seed 6: different")

# 3D (quaternion rotations, spheres) the same way; `dim` is a parameter of the lab protocols.
run_once(${OUT}/a3.h5 5 1 --set dim=3)
run_once(${OUT}/b3.h5 5 2 --set dim=3)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/a3.h5 ${OUT}/b3.h5 RESULT_VARIABLE same3)
if(NOT same3 EQUAL 0)
  message(FATAL_ERROR "two 3D runs with seed 5 wrote different files: ${OUT}/a3.h5 ${OUT}/b3.h5")
endif()
message("3D, seed 5 twice (1 and 2 threads): identical")

# libFuzzer targets for the parsers a person feeds (DEMLAB_FUZZ=ON, clang
# only, in its own build directory; see docs/testing.md "Fuzzing and sanitizers"):
#   fuzz_material   material files (parse_material)
#   fuzz_study      study files (read_study_file)
#   fuzz_run_file   HDF5 run files (read_run_file)
# Each is built with ASan + UBSan (UBSan fatal). ctest runs each for a
# bounded time (DEMLAB_FUZZ_SECONDS, default 20) from the seed corpus and
# fails on any finding; the inputs of past findings (regressions/<target>/)
# run once each. The normal build never needs any of this.
set(DEMLAB_FUZZ_SECONDS 20 CACHE STRING "seconds each bounded fuzz test runs")
set(FUZZ_OUT ${CMAKE_CURRENT_BINARY_DIR})
set(LSAN_SUPP ${CMAKE_SOURCE_DIR}/tests/sanitizers/lsan.supp)

# Seeds: the shipped material files, hand-written study files, run files written by the engine.
file(GLOB material_seeds ${CMAKE_SOURCE_DIR}/materials/*.json)
file(COPY ${material_seeds} DESTINATION ${FUZZ_OUT}/seeds/material)
add_executable(make_run_seeds make_run_seeds.cpp)
target_link_libraries(make_run_seeds PRIVATE demlab_engine)
add_custom_command(OUTPUT ${FUZZ_OUT}/seeds/run_file/snapshots.h5
                   COMMAND make_run_seeds ${FUZZ_OUT}/seeds/run_file
                   DEPENDS make_run_seeds COMMENT "fuzz: seed run files")
add_custom_target(fuzz_run_seeds ALL DEPENDS ${FUZZ_OUT}/seeds/run_file/snapshots.h5)
set(seeds_material ${FUZZ_OUT}/seeds/material)
set(seeds_study ${CMAKE_CURRENT_SOURCE_DIR}/seeds/study)
set(seeds_run_file ${FUZZ_OUT}/seeds/run_file)
# Dictionaries: the field names, so mutations reach past the first unknown field.
set(dict_material ${CMAKE_CURRENT_SOURCE_DIR}/material.dict)
set(dict_study ${CMAKE_CURRENT_SOURCE_DIR}/study.dict)
set(dict_run_file "")

foreach(target material study run_file)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE demlab_study demlab_laws demlab_materials demlab_engine)
  set(env "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0"
          "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1"
          "LSAN_OPTIONS=suppressions=${LSAN_SUPP}:print_suppressions=0"
          "DEMLAB_FUZZ_TMP=${FUZZ_OUT}/tmp")
  # Bounded run: a fresh working corpus each time, the seeds read-only.
  add_test(NAME fuzz_${target}_bounded
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_${target}> -DNAME=fuzz_${target}
                   -DSECONDS=${DEMLAB_FUZZ_SECONDS} -DWORK=${FUZZ_OUT}/work_${target}
                   -DSEEDS=${seeds_${target}} -DARTIFACTS=${FUZZ_OUT}/findings_${target}/
                   -DDICT=${dict_${target}}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  set_tests_properties(fuzz_${target}_bounded PROPERTIES LABELS fuzz ENVIRONMENT "${env}"
                       TIMEOUT 600)
  # Every past finding, once.
  file(GLOB regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}/*)
  if(regressions)
    add_test(NAME fuzz_${target}_regressions COMMAND fuzz_${target} ${regressions})
    set_tests_properties(fuzz_${target}_regressions PROPERTIES LABELS fuzz ENVIRONMENT "${env}")
  endif()
endforeach()
# The study reader alone, not the whole study library (sweeps, calibration, reports).
target_sources(fuzz_study PRIVATE ${CMAKE_SOURCE_DIR}/study/study_file.cpp ${CMAKE_SOURCE_DIR}/study/micro_groups.cpp
                                  ${CMAKE_SOURCE_DIR}/study/sampling.cpp)
target_link_libraries(fuzz_study PRIVATE PkgConfig::LUA)

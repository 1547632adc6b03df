find_package(GTest REQUIRED)
include(GoogleTest)

# Every test binary starts from tests/support/test_main.cpp: gtest's main
# with the built-in contact laws registered first, as the demlab command does.
add_library(demlab_test_main OBJECT support/test_main.cpp)
target_link_libraries(demlab_test_main PUBLIC demlab_laws GTest::gtest)

# One binary per test folder; each test is registered with ctest by name.
# Libraries beyond the engine that a folder needs follow the label.
# The fast tests, which the sanitizer builds run (./demlab.sh asan|tsan, and
# `test` after the whole suite), are the labels unit and laws: the engine,
# the laws and the parsers, the malformed-input corpora and damaged run files
# among them (ctest -L '^(unit|laws)$').
function(demlab_test_folder name label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*_test.cpp)
  if(sources)
    add_executable(${name}_tests ${sources})
    target_link_libraries(${name}_tests PRIVATE ${ARGN} demlab_study demlab_laws demlab_materials demlab_engine demlab_test_main GTest::gmock GTest::gtest)
    gtest_discover_tests(${name}_tests PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

demlab_test_folder(unit unit)
demlab_test_folder(laws laws)
# An example contact-law plugin: one file (tests/laws/plugin/central_bond.cpp)
# built as a shared library and loaded by path, as a third party's would be.
# It compiles the schema helpers it uses into itself (the engine's static
# library is not position-independent).
add_library(demlab_example_law MODULE laws/plugin/central_bond.cpp ${CMAKE_SOURCE_DIR}/engine/laws/law_schema.cpp)
target_include_directories(demlab_example_law PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(demlab_example_law PRIVATE Eigen3::Eigen)
target_compile_definitions(laws_tests PRIVATE DEMLAB_EXAMPLE_LAW="$<TARGET_FILE:demlab_example_law>")
add_dependencies(laws_tests demlab_example_law)
target_compile_definitions(unit_tests PRIVATE DEMLAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")  # fuzz_findings_test: tests/fuzz/regressions
demlab_test_folder(reports reports demlab_reports)

# Tests that run the demlab binary (calibration, sweeps, protocol checks on
# the run files they write): label lab.
function(demlab_binary_test_folder name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*_test.cpp)
  if(sources)
    add_executable(${name}_tests ${sources})
    target_link_libraries(${name}_tests PRIVATE demlab_study demlab_laws demlab_materials demlab_engine demlab_test_main GTest::gmock GTest::gtest)
    target_compile_definitions(${name}_tests PRIVATE DEMLAB_BINARY="$<TARGET_FILE:demlab>"
                                                     DEMLAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    if(DEMLAB_MPI)
      target_compile_definitions(${name}_tests PRIVATE DEMLAB_WITH_MPI=1)
    endif()
    add_dependencies(${name}_tests demlab)
    gtest_discover_tests(${name}_tests PROPERTIES LABELS lab TIMEOUT 900 DISCOVERY_TIMEOUT 60)
  endif()
endfunction()
demlab_binary_test_folder(study)
demlab_binary_test_folder(lab)
target_compile_definitions(lab_tests PRIVATE DEMLAB_EXAMPLE_LAW="$<TARGET_FILE:demlab_example_law>")
add_dependencies(lab_tests demlab_example_law)
demlab_binary_test_folder(checkpoint)  # kill -9 / SIGTERM and --restart
demlab_test_folder(lua lua demlab_lua)
add_subdirectory(lua)  # protocol runs through the demlab binary
add_subdirectory(regress)  # demlab regress end to end
add_subdirectory(bench)  # bench/vs driver and specimen files, no peers needed
add_subdirectory(docs)  # every ```sh block of README.md and docs/*.md runs (label docs)

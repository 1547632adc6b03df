# The manual's commands (README.md, docs/*.md): every ```sh block is run
# against the built demlab by run_doc_blocks.py, one test per page, so a
# command the manual shows cannot stop working unnoticed. The convention
# (which fences run, the doc-test comments) is in docs/index.md and in the
# script's own header. Label "docs".
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(FATAL_ERROR "the doc test (tests/docs) needs python3: apt-get install python3 (./demlab.sh does), "
                      "or configure with -DDEMLAB_TESTS=OFF")
endif()
set(RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run_doc_blocks.py)
file(GLOB pages CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/*.md)
foreach(page ${CMAKE_SOURCE_DIR}/README.md ${pages})
  get_filename_component(stem ${page} NAME_WE)
  add_test(NAME docs_${stem}
           COMMAND ${Python3_EXECUTABLE} ${RUNNER} --binary $<TARGET_FILE:demlab> --source ${CMAKE_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR} ${page})
  set_tests_properties(docs_${stem} PROPERTIES LABELS docs TIMEOUT 600)
endforeach()
# The runner itself: a failing block, a block past its time limit and a
# ```bash fence, dead links and bad JSON are reported by file and line; skipped and expected-status
# blocks are not.
set(SELF ${CMAKE_CURRENT_SOURCE_DIR}/selftest.md)
add_test(NAME docs_selftest
         COMMAND ${Python3_EXECUTABLE} ${RUNNER} --binary $<TARGET_FILE:demlab> --source ${CMAKE_SOURCE_DIR}
                 --work ${CMAKE_CURRENT_BINARY_DIR}
                 --expect-failures tests/docs/selftest.md:6,tests/docs/selftest.md:17,tests/docs/selftest.md:22,tests/docs/selftest.md:27,tests/docs/selftest.md:45,tests/docs/selftest.md:45,tests/docs/selftest.md:50
                 ${SELF})
set_tests_properties(docs_selftest PROPERTIES LABELS docs TIMEOUT 60)

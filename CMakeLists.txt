cmake_minimum_required(VERSION 3.25)
project(demlab VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEMLAB_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)
option(DEMLAB_MPI "MPI support for sweeps" OFF)
option(DEMLAB_ASAN "AddressSanitizer + UndefinedBehaviorSanitizer (UBSan fatal); build-asan, see docs/testing.md" OFF)
option(DEMLAB_TSAN "ThreadSanitizer; build-tsan, see docs/testing.md" OFF)
option(DEMLAB_FUZZ "libFuzzer targets for the parsers (clang; build-fuzz, see docs/testing.md)" OFF)
option(DEMLAB_TESTS "Build the GoogleTest suite" ON)
if(DEMLAB_ASAN AND DEMLAB_TSAN)
  message(FATAL_ERROR "DEMLAB_ASAN and DEMLAB_TSAN cannot be combined (use two build directories)")
endif()
if(DEMLAB_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DEMLAB_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake -B build-fuzz -DDEMLAB_FUZZ=ON ...")
endif()

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(DEMLAB_NATIVE)
  add_compile_options(-march=native)
endif()
# Sanitizers apply to every target of the build directory. The runtime
# options (LSan suppressions for libhdf5, UBSan fatal) are set on the tests
# (tests/CMakeLists.txt); tests/sanitizers/ holds the suppression files.
if(DEMLAB_ASAN OR DEMLAB_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DEMLAB_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for libFuzzer; the entry points link -fsanitize=fuzzer
endif()
if(DEMLAB_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(DEMLAB_ASAN OR DEMLAB_TSAN OR DEMLAB_FUZZ)
  # The runtime defaults (suppressions, stack traces) in every executable of this build.
  add_library(demlab_sanitizer_defaults OBJECT tests/sanitizers/sanitizer_defaults.cpp)
  target_compile_definitions(demlab_sanitizer_defaults PRIVATE
    DEMLAB_LSAN_SUPPRESSIONS="${CMAKE_SOURCE_DIR}/tests/sanitizers/lsan.supp")
  link_libraries(demlab_sanitizer_defaults)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # checkpoint files (deflate); libhdf5-dev depends on it anyway
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
find_package(Threads REQUIRED)

# Version and git revision, stored in every run file: the header is written
# when configuring and again at every build (cmake/version.cmake), so a binary
# names the revision it was built at, not the one its folder was configured at.
set(DEMLAB_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/engine/core/version.hpp)
set(DEMLAB_VERSION_ARGS -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DIN=${CMAKE_SOURCE_DIR}/engine/core/version.hpp.in
    -DOUT=${DEMLAB_VERSION_HEADER} -DPROJECT_VERSION=${PROJECT_VERSION})
execute_process(COMMAND ${CMAKE_COMMAND} ${DEMLAB_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake)
add_custom_target(demlab_version COMMAND ${CMAKE_COMMAND} ${DEMLAB_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
                  BYPRODUCTS ${DEMLAB_VERSION_HEADER} VERBATIM)

# --- engine: particles, contacts, the law interface and registry, integration, walls, I/O ---
# It knows no contact law: the built-in laws are their own library (below),
# so the linker enforces engine <- laws.
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS engine/*.cpp)
add_library(demlab_engine STATIC ${ENGINE_SOURCES})
add_dependencies(demlab_engine demlab_version)  # every library links the engine, so all wait for the header
# Probes must round exactly as the Lua arithmetic they replace: one operation at a time, no fused multiply-add.
set_source_files_properties(engine/probes/probe_set.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(demlab_engine PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(demlab_engine PUBLIC Eigen3::Eigen ${HDF5_C_LIBRARIES} ZLIB::ZLIB nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_include_directories(demlab_engine PUBLIC ${HDF5_C_INCLUDE_DIRS})
# engine/core/data_dir.cpp: a build tree's binary finds its protocols and materials in the source tree.
target_compile_definitions(demlab_engine PRIVATE DEMLAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The step loop's parallel passes use a std::thread pool (engine/core/thread_pool),
# not OpenMP: ThreadSanitizer understands std::thread, and libgomp is not instrumented.
target_link_libraries(demlab_engine PUBLIC Threads::Threads)

# --- the built-in contact laws (materials/laws), added to the registry by register_builtin_laws ---
file(GLOB LAW_SOURCES CONFIGURE_DEPENDS materials/laws/*.cpp)
add_library(demlab_laws STATIC ${LAW_SOURCES})
target_link_libraries(demlab_laws PUBLIC demlab_engine)
# The CIMNE law's four-lane kernels must round as its one-at-a-time loop: neither may fuse a multiply-add, also
# where -march=native (DEMLAB_NATIVE) offers FMA.
set_source_files_properties(materials/laws/cimne_bonded.cpp materials/laws/cimne_bonded_lanes.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# --- material files (materials/*.json): reading, checking against the law schema, writing ---
file(GLOB MATERIAL_SOURCES CONFIGURE_DEPENDS materials/*.cpp)
add_library(demlab_materials STATIC ${MATERIAL_SOURCES})
target_link_libraries(demlab_materials PUBLIC demlab_engine)

# --- report stage: extraction of macro properties, fits, gnuplot, report plugins ---
file(GLOB REPORTS_SOURCES CONFIGURE_DEPENDS reports/*.cpp)
add_library(demlab_reports STATIC ${REPORTS_SOURCES})
target_link_libraries(demlab_reports PUBLIC demlab_engine)

# --- Lua: the embedded state, the engine bindings, the protocol library (lua/demlab/*.lua) ---
file(GLOB LUA_SOURCES CONFIGURE_DEPENDS lua/*.cpp)
add_library(demlab_lua STATIC ${LUA_SOURCES})
target_link_libraries(demlab_lua PUBLIC demlab_materials demlab_reports demlab_engine PkgConfig::LUA)

# --- studies: sampling plans, sweeps, calibration (above the engine) ---
file(GLOB_RECURSE STUDY_SOURCES CONFIGURE_DEPENDS study/*.cpp)
add_library(demlab_study STATIC ${STUDY_SOURCES})
target_link_libraries(demlab_study PUBLIC demlab_lua demlab_reports demlab_materials demlab_engine PkgConfig::LUA)

# --- benchmarks: the throughput cases of `demlab bench` and the demlab side of bench/vs ---
file(GLOB_RECURSE BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
add_library(demlab_bench STATIC ${BENCH_SOURCES})
target_link_libraries(demlab_bench PUBLIC demlab_engine)

# --- the demlab command: option parsing and the run session (cli/) ---
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(demlab ${CLI_SOURCES})
target_link_libraries(demlab PRIVATE demlab_lua demlab_reports demlab_study demlab_bench demlab_laws demlab_materials demlab_engine Boost::program_options)
if(DEMLAB_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(demlab PRIVATE MPI::MPI_CXX)
  target_compile_definitions(demlab PRIVATE DEMLAB_MPI=1)
endif()

# The manual page, from the commands' own help texts (demlab --man).
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/demlab.1 COMMAND demlab --man > ${CMAKE_BINARY_DIR}/demlab.1 DEPENDS demlab
                   COMMENT "demlab.1 from the help texts")
add_custom_target(man_page ALL DEPENDS ${CMAKE_BINARY_DIR}/demlab.1)

# `cmake --install build [--prefix DIR]`: the program, its manual page, and the data an installed
# program finds beside itself in share/demlab (engine/core/data_dir.hpp).
include(GNUInstallDirs)
install(TARGETS demlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_BINARY_DIR}/demlab.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(DIRECTORY lua/demlab DESTINATION ${CMAKE_INSTALL_DATADIR}/demlab/lua FILES_MATCHING PATTERN "*.lua")
install(DIRECTORY tests_lab DESTINATION ${CMAKE_INSTALL_DATADIR}/demlab)
install(DIRECTORY materials/ DESTINATION ${CMAKE_INSTALL_DATADIR}/demlab/materials
        FILES_MATCHING PATTERN "*.json" PATTERN "*.csv" PATTERN "laws" EXCLUDE)

if(DEMLAB_TESTS OR DEMLAB_FUZZ)
  enable_testing()
endif()
if(DEMLAB_TESTS)
  add_subdirectory(tests)
endif()
if(DEMLAB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Protocol tests: the demlab binary runs Lua protocols end to end, and bad
# input ends with a clear message and a non-zero exit (expect.cmake checks
# both). Label "lab": the tests_lab protocols at CI size; label "lua": the
# quick ones.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake)
set(LAB ${CMAKE_SOURCE_DIR}/tests_lab)
set(HERE ${CMAKE_CURRENT_SOURCE_DIR})
set(OUT ${CMAKE_CURRENT_BINARY_DIR})
set(BIN $<TARGET_FILE:demlab>)

# demlab_expect(name label FAIL REGEX CMD [THEN] [EXISTS])
function(demlab_expect name label fail regex cmd)
  set(extra "")
  if(ARGC GREATER 5)
    list(APPEND extra "-DTHEN=${ARGV5}")
  endif()
  if(ARGC GREATER 6)
    list(APPEND extra "-DEXISTS=${ARGV6}")
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" -DFAIL=${fail} "-DREGEX=${regex}" ${extra} -P ${EXPECT}
           WORKING_DIRECTORY ${OUT})
  set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT 300)
endfunction()

# demlab_expect_exit(name label CODE REGEX CMD [ABSENT]): the exact exit status
# of cli/exit_codes.hpp, and a file that must not be written.
function(demlab_expect_exit name label code regex cmd)
  set(extra "")
  if(ARGC GREATER 5)
    list(APPEND extra "-DABSENT=${ARGV5}")
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" -DCODE=${code} "-DREGEX=${regex}" ${extra} -P ${EXPECT}
           WORKING_DIRECTORY ${OUT})
  set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT 300)
endfunction()

set(CHECK "${BIN}|run|${HERE}/check_run.lua|--out|${OUT}/check")

# Each tests_lab protocol end to end; the run file is then checked.
foreach(t compression_2d tension_2d compression_3d tension_3d)
  string(REGEX MATCH "^[a-z]+" kind ${t})
  demlab_expect(lab_${t} lab 0 "wrote"
    "${BIN}|run|${LAB}/uniaxial_${t}.lua|--out|${OUT}/${t}.h5"
    "${CHECK}_${t}.h5|--set|file=${OUT}/${t}.h5|--set|expect=${kind}")
endforeach()

# Quasi-static certificate: the rerun at V/2 agrees with V within the stated tolerance at the default kappa.
demlab_expect(lab_half_velocity lab 0 "rerun at V/2.*pass"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|rerun_half=true|--out|${OUT}/half.h5"
  "${CHECK}_half.h5|--set|file=${OUT}/half.h5|--set|expect=compression|--set|half=true")

# A deliberately bad gap tolerance (10 % of a radius) fails the gap check; the run file says incomplete.
demlab_expect(lab_bad_gap lab 1 "gap check failed.*tension: Gap_t = 0.0001 m exceeds"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|n=100|--set|gap_t=1e-4|--out|${OUT}/bad_gap.h5"
  "${CHECK}_bad_gap.h5|--set|file=${OUT}/bad_gap.h5|--set|expect=incomplete")

# Snapshots also as VTK.
demlab_expect(lab_vtk lab 0 "wrote"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|n=100|--set|snapshots=3|--vtk|${OUT}/vtk|--out|${OUT}/vtk.h5"
  "${CMAKE_COMMAND}|-E|true" "${OUT}/vtk/uniaxial_compression_2d.pvd")

# Bad input: clear message, non-zero exit.
demlab_expect(run_help lua 0 "--material.*--set.*--out.*--vtk.*--seed" "${BIN}|run|--help")
demlab_expect(run_syntax_error lua 1 "syntax error: .*bad_syntax.lua:3:"
  "${BIN}|run|${HERE}/bad_syntax.lua|--out|${OUT}/bad_syntax.h5")
demlab_expect(run_runtime_error lua 1 "runtime_error.lua:4: step: n = -5, expected >= 0.*stack traceback"
  "${BIN}|run|${HERE}/runtime_error.lua|--out|${OUT}/runtime_error.h5"
  "${CHECK}_runtime.h5|--set|file=${OUT}/runtime_error.h5|--set|expect=incomplete")
# Numerical faults: a stiffness typo (K_nc 1e6 too large) under a fixed, forced Δt stops at the first
# non-finite value with the step and the particle named, and the run file says incomplete; also when
# the protocol catches the error and goes on.
demlab_expect(run_diverging_stiffness_typo lua 1
  "step [0-9]+: particle [0-9]+ .index [0-9]+. (has a non-finite [a-z ,]+|has moved more than 1e154 m)[^;]*; the run diverged.*last good checkpoint: none"
  "${BIN}|run|${HERE}/diverging.lua|--set|knc=1e16|--out|${OUT}/diverging.h5"
  "${CHECK}_diverging.h5|--set|file=${OUT}/diverging.h5|--set|expect=incomplete")
demlab_expect(run_diverging_caught_by_protocol lua 1
  "the simulation diverged and the protocol went on: step [0-9]+: particle [0-9]+ .*last good checkpoint: none"
  "${BIN}|run|${HERE}/diverging.lua|--set|knc=1e16|--set|catch=true|--set|steps=2000|--out|${OUT}/diverging_caught.h5"
  "${CHECK}_diverging_caught.h5|--set|file=${OUT}/diverging_caught.h5|--set|expect=incomplete")
# The same protocol at the intended stiffness runs to its end (the test above fails for the typo, not the protocol).
demlab_expect(run_diverging_nominal lua 0 "finished 2000 steps"
  "${BIN}|run|${HERE}/diverging.lua|--set|steps=2000|--out|${OUT}/diverging_nominal.h5")
# Bad input found before any work: exit 2 and no run file (a bad material
# file used to exit 1 with an incomplete run file, an unknown --set name too).
demlab_expect_exit(run_unknown_material_field lua 2 "bad_field.json': unknown field 'densty'"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--material|${HERE}/bad_field.json|--out|${OUT}/bad_field.h5"
  "${OUT}/bad_field.h5")
demlab_expect_exit(run_missing_material lua 2 "material file '.*no_such_material.json': not found"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--material|${OUT}/no_such_material.json|--out|${OUT}/missing.h5"
  "${OUT}/missing.h5")
demlab_expect_exit(run_missing_protocol lua 2 "protocol file '.*no_such_protocol.lua' not found"
  "${BIN}|run|${OUT}/no_such_protocol.lua")
demlab_expect_exit(run_unknown_set lua 2 "--set kapa=1: the protocol has no parameter 'kapa' \\(its parameters: .*kappa"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|kapa=1|--out|${OUT}/unknown_set.h5" "${OUT}/unknown_set.h5")
demlab_expect_exit(run_malformed_set lua 2 "--set 'kappa': expected name=value"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|kappa|--out|${OUT}/malformed_set.h5" "${OUT}/malformed_set.h5")
# The manual page from the commands' own help texts: every command, its options, the exit codes.
demlab_expect(man_page lua 0 "^\\.TH DEMLAB 1.*\\.SS demo.*\\.SS run.*--keep-checkpoint.*\\.SS calibrate.*--extension.*\\.SS estimate.*--sigma-c.*\\.SS laws.*\\.SH EXIT STATUS.*\\.B 128\\+N"
  "${BIN}|--man")
# An empty protocol is bad input, refused before any work.
demlab_expect_exit(run_empty_protocol lua 2 "protocol file '.*empty_protocol.lua' is empty: nothing but white space and comments"
  "${BIN}|run|${HERE}/empty_protocol.lua|--out|${OUT}/empty.h5" "${OUT}/empty.h5")
# An output folder that does not exist is refused at once, not after the whole simulation.
demlab_expect_exit(run_out_folder_missing lua 2 "--out .*no_such_dir/x.h5: the folder '.*no_such_dir' does not exist"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|n=100|--out|${OUT}/no_such_dir/x.h5")
demlab_expect_exit(run_checkpoint_folder_missing lua 2 "--checkpoint .*no_such_dir/x.ckpt: the folder '.*no_such_dir' does not exist"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|n=100|--checkpoint|${OUT}/no_such_dir/x.ckpt|--out|${OUT}/ckpt_dir.h5"
  "${OUT}/ckpt_dir.h5")
# Seed and thread ranges: --seed -1 used to wrap to 1.8e19, --threads 999 was accepted.
demlab_expect_exit(run_seed_negative lua 2 "--seed -1: expected 0 to 9007199254740992"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|n=100|--seed|-1|--out|${OUT}/seed_negative.h5"
  "${OUT}/seed_negative.h5")
demlab_expect_exit(run_seed_too_large lua 2 "--seed 9007199254740993: expected 0 to 9007199254740992"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|n=100|--seed|9007199254740993|--out|${OUT}/seed_large.h5"
  "${OUT}/seed_large.h5")
demlab_expect_exit(run_threads_too_many lua 2 "--threads 999: expected 0 to 256"
  "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|n=100|--threads|999|--out|${OUT}/threads_999.h5"
  "${OUT}/threads_999.h5")
demlab_expect_exit(bench_threads_zero lua 2 "--threads 0: expected 1 to 256" "${BIN}|bench|--threads|0")
demlab_expect_exit(sweep_jobs_zero lua 2 "--jobs 0: expected 1 to 256" "${BIN}|sweep|nothing.lua|--jobs|0")
# A sweep's input error outside mpirun: the message and exit 2, no Open MPI MPI_ABORT banner.
add_test(NAME sweep_input_error_no_mpi_banner
         COMMAND ${CMAKE_COMMAND} "-DCMD=${BIN}|sweep|${OUT}/no_such_study.lua" -DCODE=2
                 "-DREGEX=study file '.*no_such_study.lua': no such file" -DNOT_REGEX=MPI_ABORT -P ${EXPECT}
         WORKING_DIRECTORY ${OUT})
set_tests_properties(sweep_input_error_no_mpi_banner PROPERTIES LABELS lua TIMEOUT 300)
# calibrate checks --set against both protocols before its first virtual test
# (it used to run 6 failing tests, print a row of zeros and exit 3).
demlab_expect_exit(calibrate_unknown_set lua 2 "--set bogus=1: the protocol has no parameter 'bogus'"
  "${BIN}|calibrate|default|--set|bogus=1|--out|${OUT}/calibrate_bogus" "${OUT}/calibrate_bogus")
# A report folder that cannot be created is refused before the first virtual test (it was exit 1 after it).
demlab_expect_exit(calibrate_out_not_a_folder lua 2 "--out /dev/null/calibration: '/dev/null' is not a folder"
  "${BIN}|calibrate|default|--out|/dev/null/calibration")
demlab_expect_exit(sweep_out_not_a_folder lua 2 "--out /dev/null/sweep: '/dev/null' is not a folder"
  "${BIN}|sweep|${OUT}/no_such_study.lua|--out|/dev/null/sweep")
# Work that began and failed is exit 1 (a calibration whose virtual tests all fail was exit 3, undocumented).
demlab_expect_exit(calibrate_no_result lua 1 "no virtual test gave a result.*virtual test failed \\(exit 1\\)"
  "${BIN}|calibrate|default|--compression|${HERE}/runtime_error.lua|--tension|${HERE}/runtime_error.lua|--quiet|--out|${OUT}/calibrate_no_result")
# One table of exit codes, printed by demlab --help.
demlab_expect(help_exit_codes lua 0 "demlab --help \\| --version \\| --man.*Exit status.*  0 +success.*  1 +the work began and failed.*  2 +bad input.*  4 +demlab calibrate.*  128\\+N +stopped by signal"
  "${BIN}|--help")
demlab_expect(demo_help_is_its_own lua 0 "demlab demo \\[options\\]" "${BIN}|demo|--help")
# Defaults print as typed (they printed as 0.029999999999999999).
demlab_expect(help_defaults_as_typed lua 0 "--tol-E arg \\(=0.03\\).*--tol-sigma arg \\(=0.05\\)" "${BIN}|calibrate|--help")

# The report stage on the real 2D compression and tension runs written above
# (tests/reports/real_run_test.cpp reads them from DEMLAB_REPORT_RUNS).
set_tests_properties(lab_compression_2d lab_tension_2d PROPERTIES FIXTURES_SETUP runs_2d)
add_test(NAME report_real_2d_runs COMMAND $<TARGET_FILE:reports_tests> --gtest_filter=RealRuns.*)
set_tests_properties(report_real_2d_runs PROPERTIES LABELS lab FIXTURES_REQUIRED runs_2d
  ENVIRONMENT "DEMLAB_REPORT_RUNS=${OUT}/compression_2d.h5:${OUT}/tension_2d.h5")

# The protocol sandbox (lua/sandbox.hpp): every escape is refused with a
# message naming the call, the run ends non-zero and its file says incomplete;
# the allowed parts (the library, a module beside the protocol, text load) work;
# --unsafe-lua lifts it; SIGINT stops a runaway loop.
set(SB ${HERE}/sandbox)
# the check of each case writes its own file (the cases run in parallel)
set(CHECK_INCOMPLETE "${BIN}|run|${HERE}/check_run.lua|--set|expect=incomplete|--out|${OUT}/sandbox_check_")
foreach(case
    "os_execute@os.execute is not allowed in a protocol"
    "io_popen@io.popen is not allowed in a protocol"
    "loadlib@package.loadlib is not allowed in a protocol"
    "c_module@module 'lpeg' not found.*the sandbox: modules from the protocol library and the protocol's folder only"
    "package_path@module 'passwd' not found"
    "dofile@dofile is not allowed in a protocol"
    "loadfile@loadfile is not allowed in a protocol"
    "binary_chunk@load of a binary chunk is not allowed in a protocol"
    "read_outside@demlab.material: '/etc/passwd' is outside the folders a protocol may read"
    "read_run_outside@demlab.read_run: '/etc/hostname' is outside the folders a protocol may read"
    "read_particles_outside@sim:read_particles: '/etc/passwd' is outside the folders a protocol may read")
  string(REPLACE "@" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 regex)
  demlab_expect(sandbox_${name} lua 1 "${regex}.*--unsafe-lua"
    "${BIN}|run|${SB}/${name}.lua|--out|${OUT}/sandbox_${name}.h5"
    "${CHECK_INCOMPLETE}${name}.h5|--set|file=${OUT}/sandbox_${name}.h5")
endforeach()
demlab_expect(sandbox_allowed lua 0 "sandbox ok" "${BIN}|run|${SB}/allowed.lua|--out|${OUT}/sandbox_allowed.h5")
demlab_expect(sandbox_unsafe_lua lua 0 "unsafe ok" "${BIN}|run|${SB}/unsafe_ok.lua|--unsafe-lua|--out|${OUT}/sandbox_unsafe.h5")
demlab_expect(sandbox_sigint_runaway lua 1 "interrupted \\(SIGINT\\).*marked incomplete"
  "sh|${SB}/interrupt_when_looping.sh|${OUT}/sandbox_runaway.log|${BIN}|run|${SB}/runaway.lua|--out|${OUT}/sandbox_runaway.h5"
  "${CHECK_INCOMPLETE}runaway.h5|--set|file=${OUT}/sandbox_runaway.h5")

# Bad --set values: each named with its value and what was expected, before any work.
foreach(case "n=3.5@parameter n = 3.5: expected a whole number" "n=abc@--set n=abc: expected a number"
             "kappa=-1@parameter kappa = -1: expected 0 < kappa < 1" "r_ratio=0.5@parameter r_ratio = 0.5: expected r_max / r_min >= 1"
             "aspect=0@parameter aspect = 0: expected height / width > 0" "shape=sphere@parameter shape = sphere: expected 'prism' or 'cylinder'"
             "particle_density=heavy@parameter particle_density = heavy: expected 'grain', 'bulk', 'micro'"
             "density_shell=-1@parameter density_shell = -1: expected the control volume's reach beyond each particle >= 0")
  string(REPLACE "@" ";" parts "${case}")
  list(GET parts 0 set)
  list(GET parts 1 regex)
  string(REGEX REPLACE "[^a-z_]" "_" name "${set}")
  demlab_expect(run_bad_set_${name} lua 1 "${regex}"
    "${BIN}|run|${LAB}/uniaxial_compression_2d.lua|--set|${set}|--out|${OUT}/bad_set_${name}.h5")
endforeach()

# Tool cutting (§3.8): forces, heating, wear and the heat ledger checked on the
# run file and its VTK snapshots; then the cutting report draws its figures.
# check_cutting.lua reads the report's files with io, so it runs with --unsafe-lua.
demlab_expect(lab_cutting lab 0 "wrote"
  "${BIN}|run|${LAB}/tool_cutting_2d.lua|--out|${OUT}/cutting.h5|--vtk|${OUT}/cutting_vtk"
  "${BIN}|run|${HERE}/check_cutting.lua|--unsafe-lua|--out|${OUT}/check_cutting.h5|--set|file=${OUT}/cutting.h5|--set|vtk=${OUT}/cutting_vtk")
set_tests_properties(lab_cutting PROPERTIES FIXTURES_SETUP cutting_run)
demlab_expect(lab_cutting_report lab 0 "cutting report of 1 run"
  "${BIN}|report|${OUT}/cutting.h5|--kind|cutting|--out|${OUT}/cutting_report"
  "${BIN}|run|${HERE}/check_cutting.lua|--unsafe-lua|--out|${OUT}/check_cutting_report.h5|--set|report=${OUT}/cutting_report")
set_tests_properties(lab_cutting_report PROPERTIES FIXTURES_REQUIRED cutting_run)
# Without --kind, a cutting run gets the cutting report.
demlab_expect(lab_cutting_report_default lab 0 "cutting report of 1 run"
  "${BIN}|report|${OUT}/cutting.h5|--out|${OUT}/cutting_report_default")
set_tests_properties(lab_cutting_report_default PROPERTIES FIXTURES_REQUIRED cutting_run)
# Bad cutting parameters stop before any work, naming the parameter.
demlab_expect(run_cutting_bad_velocity lua 1 "cutting: velocity = -1, expected > 0"
  "${BIN}|run|${LAB}/tool_cutting_2d.lua|--set|velocity=-1|--out|${OUT}/cutting_bad_v.h5")
demlab_expect(run_cutting_bad_hardness lua 1 "hardness = '300:6e9,hot': expected rows T:value"
  "${BIN}|run|${LAB}/tool_cutting_2d.lua|--set|hardness=300:6e9,hot|--out|${OUT}/cutting_bad_h.h5")
# A heat update step above the forward-Euler limit is refused at the first step, with the limit and a remedy.
demlab_expect(run_cutting_unstable_heat_step lua 1
  "thermal time step 0.55[0-9]* s \\(every 10000000 steps of .*exceeds the stable limit .*update more often \\(every <= "
  "${BIN}|run|${LAB}/tool_cutting_2d.lua|--set|thermal_every=10000000|--out|${OUT}/cutting_unstable.h5"
  "${CHECK}_cutting_unstable.h5|--set|file=${OUT}/cutting_unstable.h5|--set|expect=incomplete")
# SIGTERM stops one long sim:step call within a chunk of steps; the run file says incomplete; exit 128 + 15.
demlab_expect(sandbox_sigterm_long_step lua 1 "interrupted \\(SIGTERM\\) after [0-9]+ of 1000000000 steps.*marked incomplete"
  "timeout|-s|TERM|--preserve-status|4|${BIN}|run|${SB}/long_step.lua|--out|${OUT}/sandbox_long_step.h5"
  "${CHECK_INCOMPLETE}long_step.h5|--set|file=${OUT}/sandbox_long_step.h5")

# The warning after bonding when a breaking overlapped bond would push its
# pair apart with more than R_n (lua/demlab/bonding.lua, warn_overlap): once
# for 10 R_n, not for 0.1 R_n.
demlab_expect(bonding_overlap_warning lua 0
  "WARNING: bonded pairs overlap up to 1e-06 m; a bond breaking there pushes its pair apart with K_nc x overlap = 10 R_n at once[^\n]*\n\\[?checked"
  "${BIN}|run|${HERE}/overlap_warning.lua|--out|${OUT}/overlap_warning.h5")

# Moment-carrying bonds leave compaction alone: the same packing with and without kr.
demlab_expect(compaction_moment_same_packing lua 0 "same packing: 120 particles"
  "${BIN}|run|${HERE}/compaction_moment.lua|--out|${OUT}/compaction_moment.h5")
# §3.3 particle density on a square lattice: bulk and micro masses against closed forms.
demlab_expect(particle_density_lattice lua 0 "density lattice ok"
  "${BIN}|run|${HERE}/particle_density.lua|--out|${OUT}/particle_density.h5")

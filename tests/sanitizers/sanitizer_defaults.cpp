// Built into every executable of a sanitizer build (DEMLAB_ASAN, DEMLAB_TSAN,
// DEMLAB_FUZZ; CMakeLists.txt), so that the tests, the demlab binary they
// start and a binary run by hand all use the same runtime options without an
// environment to remember. Options given in ASAN_OPTIONS, LSAN_OPTIONS,
// UBSAN_OPTIONS or TSAN_OPTIONS are applied after these and win.
#ifndef DEMLAB_LSAN_SUPPRESSIONS
#error "DEMLAB_LSAN_SUPPRESSIONS: the path of tests/sanitizers/lsan.supp"
#endif

extern "C" {

// LeakSanitizer: the suppressions file lists leaks inside libhdf5 only (see the file).
const char* __lsan_default_options() { return "suppressions=" DEMLAB_LSAN_SUPPRESSIONS ":print_suppressions=0"; }

// UBSan is fatal at compile time (-fno-sanitize-recover=undefined); print where.
const char* __ubsan_default_options() { return "print_stacktrace=1"; }

// ThreadSanitizer: stop at the first report, so a race fails the test that met it.
const char* __tsan_default_options() { return "halt_on_error=1:second_deadlock_stack=1"; }

}

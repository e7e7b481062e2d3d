// Sanitizer defaults of the fuzzers and of the tests that replay their inputs
// or damage files (tests/hardening/test_fuzz_regressions.cpp,
// test_corrupt_files.cpp); the *_OPTIONS environment variables still
// override them.
//
// HDF5 1.10 leaks on its own error paths when it opens a malformed file: the
// failing H5Fopen/H5Dopen2 returns no handle that could be closed, and what
// it had read is orphaned (found by fuzz_campaign: a corrupt dataset layout
// message, a corrupt root group header, and a corrupt object header met while
// H5Dopen2 or H5Gopen2 look up the object's type, H5O_obj_type). Suppressed
// are leaks whose stack passes through those internal steps of opening only,
// so that what our code must free itself (variable-length strings
// it read) still reports. Matching names inside libhdf5, which has no frame
// pointers, needs the slow unwinder.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:H5F_open\nleak:H5D_open\nleak:H5O_obj_type\n";
}

// A corrupt object header makes HDF5 ask malloc for absurd sizes (found by
// fuzz_campaign: 0xfbfb…fb bytes); it handles the null that malloc returns
// in production, which AddressSanitizer otherwise turns into an abort.
extern "C" const char* __asan_default_options() { return "fast_unwind_on_malloc=0:allocator_may_return_null=1"; }

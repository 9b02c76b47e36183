// Compiled into the executables of the sanitizer build only (ROTOWARP_SANITIZE): the sanitizers'
// settings as defaults, so that every run has them, ctest's and the commands the CLI tests start,
// without anything in the environment (README.md here says why each is there).
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libx264.so\n";  // 166 bytes in 3 allocations the encoder keeps past its close
}
extern "C" const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

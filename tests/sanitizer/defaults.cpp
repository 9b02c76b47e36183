// Compiled into the executables of the sanitizer build only (ROTOWARP_SANITIZE): the sanitizers'
// settings as defaults, so that every run has them, ctest's and the commands the CLI tests start,
// without anything in the environment (README.md here says why each is there).

// Libraries stay loaded to the end of the process: the Vulkan loader unloads its driver and
// layers at vkDestroyInstance, and GLFW its X11 libraries at glfwTerminate, before LeakSanitizer
// looks. A leak in an unloaded library has no name then ("<unknown module>"), so it can neither
// be told apart from one of ours nor suppressed. An executable's definition of dlclose comes
// before libc's for every library it loads.
extern "C" int dlclose(void*) { return 0; }

extern "C" const char* __lsan_default_suppressions() {
  return
      // 166 bytes in 3 allocations the encoder keeps past its close.
      "leak:libx264.so\n"
      // The validation layer's own state under synchronization validation. Vulkan objects the
      // project fails to destroy are the layer's to report (vkDestroyDevice), and fail the tests.
      "leak:libVkLayer_khronos_validation.so\n";
}
extern "C" const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

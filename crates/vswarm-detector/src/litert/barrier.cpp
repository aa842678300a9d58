// An exception barrier for LiteRT calls that throw C++ exceptions through its C API (LiteRT 2.1.4's
// LiteRtCreateModelFromFile does on some damaged model files; found by fuzzing). A C++ exception
// unwinding into Rust aborts the process, so the call is made here, where it can be caught.
#include <cstring>
#include <exception>

// Calls `create(path, model)` and stores its status; returns 1 with the exception's message in
// `what` if it threw, else 0.
extern "C" int vswarm_litert_create_model_from_file(
    unsigned (*create)(const char*, void**), const char* path, void** model, unsigned* status,
    char* what, unsigned long what_len) {
  try {
    *status = create(path, model);
    return 0;
  } catch (const std::exception& e) {
    std::strncpy(what, e.what(), what_len - 1);
  } catch (...) {
    std::strncpy(what, "an exception that is not a std::exception", what_len - 1);
  }
  what[what_len - 1] = '\0';
  return 1;
}

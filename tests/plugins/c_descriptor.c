/* Hand-written plugin descriptors in plain C (no SDK), for the loader tests. One source, built
 * several times; the compile definitions decide what is wrong with each library:
 *   C_TYPE_NAME     the one type's name
 *   C_ABI_MAJOR/MINOR, C_MAGIC  what the descriptor claims
 *   C_NO_ENTRY      define to leave out beckon_plugin_library (a .so that is no plugin) */
#include "beckon/plugin_abi.h"

#ifndef C_TYPE_NAME
#error "C_TYPE_NAME is required"
#endif
#ifndef C_ABI_MAJOR
#define C_ABI_MAJOR BECKON_ABI_MAJOR
#endif
#ifndef C_ABI_MINOR
#define C_ABI_MINOR BECKON_ABI_MINOR
#endif
#ifndef C_MAGIC
#define C_MAGIC BECKON_ABI_MAGIC
#endif

static int c_instance;

static void* c_create(const beckon_host_api* host, char* err, size_t errlen) {
  (void)host;
  (void)err;
  (void)errlen;
  return &c_instance;
}

static void c_destroy(void* instance) { (void)instance; }

static int c_transition(void* instance, beckon_transition transition, char* err, size_t errlen) {
  (void)instance;
  (void)transition;
  (void)err;
  (void)errlen;
  return BECKON_OK;
}

static const beckon_type_desc c_types[1] = {{
    C_TYPE_NAME, BECKON_KIND_SENSOR, "1.0.0", "A plugin type described by hand in C.", "Apache-2.0",
    NULL, 0, NULL, 0, c_create, c_destroy, c_transition}};

static const beckon_library_desc c_library = {
    C_MAGIC, sizeof(beckon_library_desc), C_ABI_MAJOR, C_ABI_MINOR, 1, c_types, "hand-written C", {NULL}};

#ifdef C_NO_ENTRY
/* Something to export, so the library is a valid .so without the entry point. */
BECKON_EXPORT const void* not_a_beckon_entry(void) { return &c_library; }
#else
BECKON_EXPORT const beckon_library_desc* beckon_plugin_library(void) { return &c_library; }
#endif

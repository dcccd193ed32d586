# Plugins that exist only for the tests. They are built with beckon_add_plugin like any plugin,
# but into their own directory (not lib/beckon/plugins, so neither the default search path nor
# `beckon plugins` ever sees them) and they are never installed.
#
# A directory marked EXCLUDE_FROM_ALL contributes no install rules to its parent; each target
# is put back into `all` below so the plugins are still built by a plain build.
set_property(DIRECTORY PROPERTY EXCLUDE_FROM_ALL TRUE)

set(BECKON_TEST_PLUGIN_DIR ${PROJECT_BINARY_DIR}/test-plugins)
set(BECKON_TEST_PLUGIN_DIR ${BECKON_TEST_PLUGIN_DIR} PARENT_SCOPE)
set(test_plugins)

function(beckon_add_test_plugin name)
  beckon_add_plugin(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${BECKON_TEST_PLUGIN_DIR}
    EXCLUDE_FROM_ALL FALSE)
endfunction()

# C++ plugins on the SDK (libbeckon_testplugin_good.so, libbeckon_testplugin_throwing.so).
beckon_add_test_plugin(testplugin_good SOURCES good.cpp)
beckon_add_test_plugin(testplugin_throwing SOURCES throwing.cpp)
beckon_add_test_plugin(testplugin_sdk SOURCES sdk_edges.cpp)
list(APPEND test_plugins testplugin_good testplugin_throwing testplugin_sdk)

# Hand-written C descriptors: name, then compile definitions saying what is wrong with it.
function(beckon_add_c_test_plugin name)
  beckon_add_test_plugin(${name} SOURCES c_descriptor.c)
  target_compile_definitions(${name} PRIVATE ${ARGN})
  # The shared warning list has C++-only flags; keep the C compiler quiet about them.
  get_target_property(opts ${name} COMPILE_OPTIONS)
  list(REMOVE_ITEM opts -Wnon-virtual-dtor)
  set_target_properties(${name} PROPERTIES COMPILE_OPTIONS "${opts}" C_STANDARD 11)
endfunction()
beckon_add_c_test_plugin(testplugin_abi_major C_TYPE_NAME="test.abi_major" C_ABI_MAJOR=2 C_ABI_MINOR=0)
beckon_add_c_test_plugin(testplugin_abi_minor C_TYPE_NAME="test.abi_minor" C_ABI_MINOR=9)
beckon_add_c_test_plugin(testplugin_abi_minor0 C_TYPE_NAME="test.abi_minor0" C_ABI_MINOR=0)
beckon_add_c_test_plugin(testplugin_bad_magic C_TYPE_NAME="test.bad_magic" C_MAGIC=0x12345678u)
beckon_add_c_test_plugin(testplugin_no_entry C_TYPE_NAME="test.no_entry" C_NO_ENTRY)
beckon_add_c_test_plugin(testplugin_duplicate_a C_TYPE_NAME="test.duplicate")
beckon_add_c_test_plugin(testplugin_duplicate_b C_TYPE_NAME="test.duplicate")
list(APPEND test_plugins testplugin_abi_major testplugin_abi_minor testplugin_abi_minor0 testplugin_bad_magic
  testplugin_no_entry testplugin_duplicate_a testplugin_duplicate_b)

set(BECKON_TEST_PLUGINS ${test_plugins} PARENT_SCOPE)

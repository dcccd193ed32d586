# bench.ping and bench.pong: built into <build>/bench-plugins, outside the host's default search
# path, and never installed (the parent adds this directory with EXCLUDE_FROM_ALL). Load them
# with BECKON_PLUGIN_PATH=<build>/bench-plugins.
foreach(name ping pong)
  beckon_add_plugin(bench_${name} SOURCES ${name}.cpp)
  set_target_properties(bench_${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${BECKON_BENCH_PLUGIN_DIR})
endforeach()

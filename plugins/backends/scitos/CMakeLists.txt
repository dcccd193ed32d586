# backend.scitos: the Scitos G5 backend. Its motor safety (no DDS) is tested directly by
# unit_scitos_safety.
beckon_plugin_core(scitos_core SOURCES safety.cpp)
beckon_add_plugin(scitos SOURCES scitos.cpp LIBRARIES scitos_core beckon::geometry beckon::text)

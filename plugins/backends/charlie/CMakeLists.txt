# backend.charlie. Its decisions (commander.cpp: mapping, refusals, keep-alives, the stale
# timeout, answers) and its URL parser are a core without network or bus, tested by
# unit_charlie_backend; the WebSocket client (Boost.Beast, header-only) is the plugin's own.
beckon_plugin_core(charlie_backend_core SOURCES commander.cpp url.cpp LIBRARIES beckon::charlie)
beckon_add_plugin(charlie SOURCES charlie.cpp ws_client.cpp LIBRARIES charlie_backend_core beckon_dep::beast)

# backend.charlie_sim: lib/charlie's simulated robot behind a WebSocket server (Boost.Beast,
# header-only). Tested across processes by integration.Charlie.* against backend.charlie.
beckon_add_plugin(charlie_sim SOURCES charlie_sim.cpp LIBRARIES beckon::charlie beckon::files beckon::text beckon_dep::beast)

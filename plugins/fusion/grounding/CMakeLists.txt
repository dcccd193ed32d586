# fusion.grounding over beckon::deixis (seed 003's deictic grounding).
beckon_add_plugin(fusion_grounding SOURCES grounding.cpp LIBRARIES beckon::deixis beckon::geometry beckon::text)

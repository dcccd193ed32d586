# world.objects: the world model of deictic grounding (lib/deixis), from a YAML file and updates.
beckon_add_plugin(world_objects SOURCES world_objects.cpp LIBRARIES beckon::deixis beckon::text)

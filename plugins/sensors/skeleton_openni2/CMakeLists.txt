# skeleton.openni2 links OpenNI2 (Debian: libopenni2-dev) and loads libNiTE2.so at run time
# (dlopen): NiTE2 is proprietary and packaged nowhere, so it has no headers to build against.
beckon_add_plugin(skeleton_openni2 SOURCES skeleton_openni2.cpp
  LIBRARIES beckon_dep::openni2 beckon::skeleton Threads::Threads ${CMAKE_DL_LIBS})
# libOpenNI2's static initialisers allocate process-wide state that its unloading never frees:
# each load and unload of this plugin (the registry indexing it, a deployment ending) would leak
# it again. Once loaded, the plugin and libOpenNI2 stay loaded (GStreamer never unloads a plugin).
target_link_options(skeleton_openni2 PRIVATE "LINKER:-z,nodelete")

# skeleton.openni2 loads libNiTE2.so and libOpenNI2.so.0 at run time (dlopen) and declares the
# few functions it calls itself (skeleton_openni2.cpp), so building it needs neither library:
# NiTE2 is proprietary and not packaged, OpenNI2 is not a build dependency of beckon.
beckon_add_plugin(skeleton_openni2 SOURCES skeleton_openni2.cpp
  LIBRARIES beckon::skeleton Threads::Threads ${CMAKE_DL_LIBS})

# audio.alsa loads libasound.so.2 at run time (dlopen) and declares the few alsa-lib functions it
# calls itself (alsa_capture.cpp), so building it needs no alsa-lib headers (libasound2-dev).
beckon_add_plugin(audio_alsa SOURCES audio_alsa.cpp alsa_capture.cpp
  LIBRARIES beckon::audio Threads::Threads ${CMAKE_DL_LIBS})

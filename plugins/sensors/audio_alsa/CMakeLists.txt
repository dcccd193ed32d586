# audio.alsa: live capture with alsa-lib (Debian: libasound2-dev), whose headers stay in
# alsa_capture.cpp.
beckon_add_plugin(audio_alsa SOURCES audio_alsa.cpp alsa_capture.cpp
  LIBRARIES beckon_dep::alsa beckon::audio Threads::Threads)

# audio.direction. The DSP (FFT, SRP-PHAT, framing; no DDS) is tested directly by
# unit_audio_direction.
beckon_plugin_core(audio_direction_dsp SOURCES doa.cpp LIBRARIES beckon::geometry)
beckon_add_plugin(audio_direction SOURCES audio_direction.cpp LIBRARIES audio_direction_dsp)

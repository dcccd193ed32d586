# beckon::audio: sound files read into 16-bit PCM, resampled, downmixed; WAV written. For audio
# sources and recognisers; installed for third-party plugins.
beckon_library(audio SHARED INSTALL SOURCES src/audio.cpp)

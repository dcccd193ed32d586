# beckon::audio: sound files read into 16-bit PCM (libsndfile), resampled (libsoxr), downmixed;
# WAV written. For audio sources and recognisers; installed for third-party plugins.
beckon_library(audio SHARED INSTALL SOURCES src/audio.cpp PRIVATE beckon_dep::sndfile beckon_dep::soxr beckon::files)

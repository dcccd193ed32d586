# The DSP (FFT, SRP-PHAT, framing) is a static library of its own so unit_audio_direction tests
# it without DDS; hidden symbols, so nothing of it is exported from the plugin.
add_library(audio_direction_dsp STATIC doa.cpp)
target_include_directories(audio_direction_dsp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(audio_direction_dsp PUBLIC cxx_std_20)
target_compile_options(audio_direction_dsp PRIVATE ${BECKON_WARNINGS})
set_target_properties(audio_direction_dsp PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
beckon_add_plugin(audio_direction SOURCES audio_direction.cpp LIBRARIES audio_direction_dsp)

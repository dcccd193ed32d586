# beckon::audio: WAV/raw reading, PCM16 conversion, band-limited resampling, downmix. For audio
# sources and recognisers; it depends on nothing but the C++ standard library.
add_library(beckon_audio SHARED src/audio.cpp)
add_library(beckon::audio ALIAS beckon_audio)
target_include_directories(beckon_audio PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(beckon_audio PUBLIC cxx_std_20)
target_compile_options(beckon_audio PRIVATE ${BECKON_WARNINGS})
set_target_properties(beckon_audio PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 1 EXPORT_NAME audio)
install(TARGETS beckon_audio EXPORT beckonTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/beckon/audio.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beckon)

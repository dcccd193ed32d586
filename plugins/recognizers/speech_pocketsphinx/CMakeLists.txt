# speech.pocketsphinx and `beckon eval speech`. pocketsphinx (Debian: libpocketsphinx-dev,
# pocketsphinx-en-us) stays private to this folder; the eval's plot is tools/eval_plot.
find_package(PkgConfig REQUIRED)
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx)

# Endpointer, recogniser and stream: shared by the plugin and the evaluator.
add_library(beckon_speech STATIC endpointer.cpp recognizer.cpp stream.cpp)
target_include_directories(beckon_speech PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(beckon_speech SYSTEM PRIVATE ${POCKETSPHINX_INCLUDE_DIRS})
target_link_libraries(beckon_speech PRIVATE ${POCKETSPHINX_LIBRARIES})
target_compile_options(beckon_speech PRIVATE ${BECKON_WARNINGS})
set_target_properties(beckon_speech PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

beckon_add_plugin(speech_pocketsphinx SOURCES speech_pocketsphinx.cpp LIBRARIES beckon_speech beckon_grammar)

add_executable(beckon-eval-speech eval_speech.cpp)
target_link_libraries(beckon-eval-speech PRIVATE beckon_speech beckon_grammar beckon_audio beckon_sdk beckon_eval_plot)
target_compile_options(beckon-eval-speech PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon-eval-speech RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

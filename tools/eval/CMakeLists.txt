# beckon-eval: `beckon eval speech|gestures|scenario`. Built without pocketsphinx, `eval speech`
# says so.
set(sources main.cpp gestures.cpp scenarios.cpp)
set(libraries beckon::cli beckon::gesture beckon::plot beckon_scenario Threads::Threads)
if(TARGET beckon_speech)
  list(APPEND sources speech.cpp)
  list(APPEND libraries beckon::speech beckon::grammar beckon::audio)
else()
  list(APPEND sources speech_unavailable.cpp)
endif()
beckon_tool(beckon-eval SOURCES ${sources} LIBRARIES ${libraries})

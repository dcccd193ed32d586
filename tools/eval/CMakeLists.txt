# `beckon eval speech|gestures|scenario`: the evaluators.
if(TARGET beckon_speech)
  beckon_tool(beckon-eval-speech SOURCES eval_speech.cpp
    LIBRARIES beckon::speech beckon::grammar beckon::audio beckon::plot beckon::sdk)
endif()
beckon_tool(beckon-eval-gestures SOURCES eval_gestures.cpp LIBRARIES beckon::gesture beckon::plot)
beckon_tool(beckon-eval-scenario SOURCES eval_scenario.cpp LIBRARIES beckon_scenario beckon::plot Threads::Threads)

# speech.pocketsphinx over beckon::speech (pocketsphinx stays inside that library) and
# beckon::grammar.
beckon_add_plugin(speech_pocketsphinx SOURCES speech_pocketsphinx.cpp LIBRARIES beckon::speech beckon::grammar)

beckon_add_plugin(intent_grammar SOURCES intent_grammar.cpp LIBRARIES beckon::grammar)

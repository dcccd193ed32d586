# `beckon grammar expand|parse`.
beckon_tool(beckon-grammar SOURCES grammar_tool.cpp LIBRARIES beckon::cli beckon::grammar beckon_host)

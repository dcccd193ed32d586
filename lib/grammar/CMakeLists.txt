# beckon::grammar: JSGF grammars, parsed, matched with tags, slots and numbers, and expanded.
# Pure C++20; installed for third-party plugins.
beckon_library(grammar SHARED INSTALL SOURCES src/parse.cpp src/match.cpp src/numbers.cpp src/export.cpp
  PUBLIC beckon::text)
# The shipped grammars (numbers.gram, ...) are an import fallback: installed tree first, then
# the source tree for builds that are not installed.
target_compile_definitions(beckon_grammar PRIVATE
  BECKON_GRAMMAR_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/beckon/grammars"
  BECKON_GRAMMAR_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/grammars")
install(DIRECTORY grammars/ DESTINATION ${CMAKE_INSTALL_DATADIR}/beckon/grammars FILES_MATCHING PATTERN "*.gram")

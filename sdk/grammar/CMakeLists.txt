# JSGF grammars: parsing, matching with tags/slots/numbers, expansion. Pure C++20.
add_library(beckon_grammar SHARED src/parse.cpp src/match.cpp src/numbers.cpp src/export.cpp)
add_library(beckon::grammar ALIAS beckon_grammar)
target_include_directories(beckon_grammar PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(beckon_grammar PUBLIC cxx_std_20)
target_link_libraries(beckon_grammar PRIVATE ${CMAKE_DL_LIBS})
target_compile_options(beckon_grammar PRIVATE ${BECKON_WARNINGS})
# The shipped grammars (numbers.gram, ...) are an import fallback: installed tree first, then
# the source tree for builds that are not installed.
target_compile_definitions(beckon_grammar PRIVATE
  BECKON_GRAMMAR_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/beckon/grammars"
  BECKON_GRAMMAR_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/grammars")
set_target_properties(beckon_grammar PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 1 EXPORT_NAME grammar)

install(TARGETS beckon_grammar EXPORT beckonTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/beckon/grammar.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beckon)
install(DIRECTORY grammars/ DESTINATION ${CMAKE_INSTALL_DATADIR}/beckon/grammars FILES_MATCHING PATTERN "*.gram")

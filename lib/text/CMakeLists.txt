# beckon::text: diagnostics at file positions (configs, grammars), numbers in log lines and
# "did you mean" suggestions.
beckon_library(text INSTALL SOURCES src/text.cpp)

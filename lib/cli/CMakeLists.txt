# beckon::cli: the one command-line parser (CLI11) of `beckon` and the beckon-* programs: usage
# lines, help, exit codes and the finite-number check.
beckon_library(cli SOURCES src/cli.cpp PUBLIC CLI11::CLI11)

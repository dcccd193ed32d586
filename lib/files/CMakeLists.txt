# beckon::files: atomic file writes (write, fsync, rename) and self-removing temp folders.
beckon_library(files SOURCES src/files.cpp)

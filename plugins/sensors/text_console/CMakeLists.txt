beckon_add_plugin(text_console SOURCES text_console.cpp LIBRARIES Threads::Threads)

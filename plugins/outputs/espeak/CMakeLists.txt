# output.espeak links the espeak-ng library (Debian: libespeak-ng-dev). Its header stays private
# to this plugin: nothing else in the tree includes <espeak-ng/speak_lib.h>.
beckon_add_plugin(espeak_output SOURCES espeak_output.cpp LIBRARIES beckon_dep::espeak beckon::audio Threads::Threads)

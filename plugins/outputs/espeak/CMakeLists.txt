# output.espeak links the espeak-ng library (Debian: libespeak-ng-dev). Its header stays private
# to this plugin: nothing else in the tree includes <espeak-ng/speak_lib.h>.
find_path(ESPEAK_NG_INCLUDE_DIR espeak-ng/speak_lib.h REQUIRED)
find_library(ESPEAK_NG_LIBRARY NAMES espeak-ng REQUIRED)
beckon_add_plugin(espeak_output SOURCES espeak_output.cpp LIBRARIES ${ESPEAK_NG_LIBRARY} beckon::audio Threads::Threads)
target_include_directories(espeak_output PRIVATE ${ESPEAK_NG_INCLUDE_DIR})

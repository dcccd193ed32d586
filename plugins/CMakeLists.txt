# Bundled plugins, one folder each, grouped by kind.
add_subdirectory(sensors/text_console)
add_subdirectory(sensors/audio_file)
add_subdirectory(sensors/audio_alsa)
add_subdirectory(recognizers/intent_keywords)
add_subdirectory(recognizers/intent_grammar)
add_subdirectory(recognizers/audio_direction)
add_subdirectory(backends/diffdrive_sim)
add_subdirectory(outputs/espeak)

# beckon::recording: the recording format (bus traffic as JSON lines) that `beckon record`,
# `beckon play`, `--bus-log`, replay.file and skeleton.file share. Header-only.
beckon_library(recording PUBLIC beckon::sdk)

# Spoken commands from recordings -> pocketsphinx with the robot's JSGF grammar -> the same
# grammar into intents -> a simulated robot; replies ("Again, please.") spoken to WAV files.
#   beckon run configs/speech-files.yaml --clock replay
#   SPEECH_INPUT=my-recordings/labels.tsv beckon run configs/speech-files.yaml
# The default input is the team's shared recording "go forward ten meters" (../shared/data).
# For a live microphone, see configs/speech-live.yaml.
beckon: 1
name: speech-files
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
linger: 55           # s after the last recording: ten metres at the robot's 0.2 m/s
qos:
  beckon/audio: {reliability: reliable, depth: 1000}   # not one chunk lost, even under replay
instances:
  - name: recordings
    plugin: audio.file
    params:
      input: ${SPEECH_INPUT:-../../shared/data/speech/pocketsphinx/goforward.raw}
      rate: 16000
      mono: true
  - name: ears
    plugin: speech.pocketsphinx
    params:
      grammar: grammars/diffdrive.gram   # relative to this file
  - name: grammar
    plugin: intent.grammar
    params:
      grammar: grammars/diffdrive.gram
  - name: robot
    plugin: backend.diffdrive_sim
  - name: voice
    plugin: output.espeak

# A robot that listens: the Kinect v1's four microphones (or any ALSA device) -> speaker
# direction and speech recognition -> intents -> a simulated robot; replies on the sound device.
#   beckon run configs/speech-live.yaml
#   MIC=hw:1,0 MIC_CHANNELS=4 beckon run configs/speech-live.yaml
# Without a sound card, audio.alsa fails configure naming the device (see its README).
beckon: 1
name: speech-live
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
instances:
  - name: mic
    plugin: audio.alsa
    params:
      device: ${MIC:-default}
      rate: 16000
      channels: ${MIC_CHANNELS:-1}
  - name: where
    plugin: audio.direction        # needs >= 2 channels; with one it logs why and stays quiet
  - name: ears
    plugin: speech.pocketsphinx
    params:
      grammar: grammars/diffdrive.gram
  - name: grammar
    plugin: intent.grammar
    params:
      grammar: grammars/diffdrive.gram
  - name: robot
    plugin: backend.diffdrive_sim
  - name: voice
    plugin: output.espeak
    params:
      output: device

# Ten minutes of hand movement that is no command (cloud.synthetic's idle step): either hand, in
# either zone, moving, showing three fingers, a thumb up, a pointing finger, or hanging at rest.
# configs/scenarios/charlie-idle.yaml counts the commands it causes, unlocked and locked.
steps:
  - {idle: 600}

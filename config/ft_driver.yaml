# cfid-ft-driver: the simulated sensor (no hardware needed).
# The sim plays a demonstration CSV (the contact wrench of A on B in B's frame) as raw
# ATI Net CAN OEM gauge frames through the same protocol and compensation code as a real
# sensor, so FT_WRENCH reproduces the CSV (to the gauges' resolution, ~0.01 N).
#   build/bin/cfid-ft-driver --config config/ft_driver.yaml
#   build/bin/cfid-ft-driver --config config/ft_driver.yaml --transport sim:OTHER.csv
# Relative paths are resolved against this file's folder. demos/rect_corner_2d.csv is a
# simulated demonstration of the bundled 2D task (`cfid simulate --sequence
# "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" --seed 1` on its model).
transport:
  url: "sim:demos/rect_corner_2d.csv"

sensor:
  protocol: ati_netcan
  base_id: 0
  poll_rate_hz: 1000          # the CSV's rate; the sim answers every poll
  calibration: from_sensor    # the sim answers calibration reads like a real board
  reading: load_on_sensor     # ATI: the load the tool exerts on the sensor

sim:
  loop: false                 # the driver exits at the end of the file
  lead_in_s: 0.5              # free samples before the file, for the tare at start
  gravity: [0.0, 0.0, -9.81]  # sensor frame, for the payload the sim hangs on the sensor
  bias: [0.8, -0.5, 1.2, 0.02, -0.015, 0.01]   # the sim sensor's own offset (removed by the tare)
  serial: "SIM00001"

bias:
  tare_at_start: true
  tare_samples: 300
  tare_max_force: 1.0         # N: FT_COMMAND TARE is refused while the biased |f| is above (in contact); TARE_FORCED tares anyway

payload:
  enabled: true
  gripper: {mass: 0.60, com: [0.0, 0.0, 0.045]}
  object:  {mass: 0.20, com: [0.0, 0.0, 0.12]}

gravity:
  source: fixed
  fixed: [0.0, 0.0, -9.81]    # sensor frame (sensor z up)

frames:
  sensor_to_gripper: {translation: [0.0, 0.0, 0.03], rpy: [0.0, 0.0, 0.0]}
  gripper_to_object: {translation: [0.0, 0.0, 0.09], rpy: [0.0, 0.0, 0.0]}

lcm:
  url: ""                     # --lcm-url, $LCM_DEFAULT_URL, or udpm://239.255.76.67:7667?ttl=0&recv_buf_size=2097152
  channels: {raw: FT_RAW, wrench: FT_WRENCH, status: FT_STATUS, command: FT_COMMAND}

# B's pose in the base frame on OBJECT_POSE with every wrench (the estimator's motion witness),
# from the robot state's flange pose (ROBOT_STATE with position) through gravity.flange_to_sensor
# and frames. The robot state is subscribed to for it even with gravity.source: fixed.
publish_object_pose: false
status_rate_hz: 10
realtime: {priority: 80, cpu: -1}   # used with --realtime only

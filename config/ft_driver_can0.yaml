# cfid-ft-driver on a real ATI Net CAN OEM (or Schunk FT-CAN) sensor on SocketCAN can0,
# mounted on a robot flange that publishes its state on ROBOT_STATE (cfid.robot_state_t).
#   sudo ip link set can0 up type can bitrate 1000000
#   build/bin/cfid-ft-driver --config config/ft_driver_can0.yaml --realtime
# For a USB-CAN (slcan) adapter: --transport slcan:/dev/ttyACM0 (bit rate below).
# Identify the payload first: record FT_RAW and ROBOT_STATE at 10+ static poses with
# lcm-logger, then `cfid ft-calibrate LOG --update-config config/ft_driver_can0.yaml`.
transport:
  url: "socketcan:can0"
  slcan: {bitrate: 1000000, tty_baudrate: 115200, timestamps: false, reply_timeout_ms: 500}
  reconnect: {min_ms: 100, max_ms: 5000}

sensor:
  protocol: ati_netcan
  base_id: 0                  # the board's base ID (DIP switches / 0xD command)
  poll_rate_hz: 1000          # 1 Mbit/s carries ~3300 polls/s at most
  info_timeout_ms: 100
  info_retries: 3
  active_calibration: -1      # 0..15 selects a calibration at start; -1 leaves it
  calibration: from_sensor    # or {matrix: [[...]x6], counts_per_force: , counts_per_torque: }
  reading: load_on_sensor

bias:
  tare_at_start: true         # keep the tool free for the first tare_samples
  tare_samples: 500

payload:
  enabled: true
  gripper: {mass: 0.85, com: [0.0, 0.0, 0.062], inertia: [0.0012, 0.0012, 0.0008, 0, 0, 0]}
  # object: {mass: 0.25, com: [0.0, 0.0, 0.15]}   # B, when the gripper holds it

gravity:
  source: robot_state
  robot_state_channel: ROBOT_STATE
  world: [0.0, 0.0, -9.81]    # gravity in the robot's base frame
  flange_to_sensor: {translation: [0.0, 0.0, 0.02], rpy: [0.0, 0.0, 0.0]}
  timeout_ms: 50              # older robot states clear the COMPENSATED bit
  inertia: true               # when the robot state carries accelerations

frames:
  sensor_to_gripper: {translation: [0.0, 0.0, 0.035], rpy: [0.0, 0.0, 0.7853981634]}
  gripper_to_object: {translation: [0.0, 0.0, 0.11], quaternion: [1.0, 0.0, 0.0, 0.0]}

lcm:
  url: ""
  channels: {raw: FT_RAW, wrench: FT_WRENCH, status: FT_STATUS, command: FT_COMMAND}

# B's pose in the base frame on OBJECT_POSE with every wrench (the estimator's motion witness),
# from the robot state's flange pose (ROBOT_STATE with position) through gravity.flange_to_sensor
# and frames. The robot state is subscribed to for it even with gravity.source: fixed.
publish_object_pose: false
status_rate_hz: 10
realtime: {priority: 80, cpu: 1, lock_memory: true}

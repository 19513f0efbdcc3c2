# Thesis ch. 4 robustness: the first 20 s of room_slam_medium.yaml (same path, same camera),
# for a camera blackout of 1 s. The simulator renders every frame; the blackout is injected
# when the export is played, as a real camera that goes dark would deliver black frames:
#   mavis sim scenarios/room_slam_blackout.yaml --out D
#   mavis slam D --out RUN --black-frames 8:1     # frames of [8 s, 9 s) black
# The run's metrics.json says whether and how fast the system relocalised after 9 s (target:
# within 1 s). scripts/slam_sweep.sh does the same on the 60 s flights (black at 20 s).
name: room_slam_blackout
duration_s: 20
seed: 1
scene: {generator: room, seed: 1}
vehicles:
  - name: mav0
    type: kinematic
    trajectory:
      type: smooth_random
      box_min_world: [-2.5, -2.0, 1.2]
      box_max_world: [2.5, 1.0, 2.0]
      num_waypoints: 26
      min_step_m: 1.0
      speed_mps: 0.8
      min_segment_s: 1.5
      max_yaw_step_deg: 45
      max_acceleration_mps2: 2.0
      seed: 1  # path seed
      excitation: {amplitude_m: 0.03, yaw_amplitude_deg: 3, frequency_hz: 0.7}
    sensors:
      cameras:
        - {name: cam0, preset: front_640x360, read_noise_sigma_dn: 1.0}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}

# Thesis ch. 4 accuracy target, excitation level "low": a 60 s flight through the room
# with a forward camera (640x360, 90 deg across, 20 Hz):
# slow (0.4 m/s), gentle turns (yaw steps of up to 20 deg between waypoints), almost no shake.
# A kinematic vehicle follows a seeded minimum-snap random path exactly (no controller), so the
# images, the IMU and the ground truth agree to the nanosecond. The box keeps the camera 2 m or
# more from the walls and clear of the pillar and shelves.
#   mavis sim scenarios/room_slam_low.yaml --out D && mavis slam D --out RUN
# Other flights through the same room: scripts/slam_sweep.sh changes the path seed (the line
# marked "path seed") and the noise seed (--seed).
name: room_slam_low
duration_s: 60
seed: 1
scene: {generator: room, seed: 1}
vehicles:
  - name: mav0
    type: kinematic
    trajectory:
      type: smooth_random
      box_min_world: [-2.5, -2.0, 1.2]
      box_max_world: [2.5, 1.0, 2.0]
      num_waypoints: 16
      min_step_m: 0.8
      speed_mps: 0.4
      min_segment_s: 1.5
      max_yaw_step_deg: 20
      max_acceleration_mps2: 1.0
      seed: 1  # path seed
      excitation: {amplitude_m: 0.01, yaw_amplitude_deg: 1, frequency_hz: 0.5}
    sensors:
      cameras:
        - {name: cam0, preset: front_640x360, read_noise_sigma_dn: 1.0}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}

# An EuRoC-like dataset: a stereo VI-sensor (EuRoC cam0 and cam1, 20 Hz, and the 200 Hz
# ADIS16448 IMU) moved exactly along a seeded minimum-snap random flight with a small
# excitation on every axis, as a kinematic vehicle (no controller: the IMU sees the
# trajectory's own derivatives). The box keeps clear of the room's pillar and shelves.
name: room_smooth_random
duration_s: 30
seed: 1
scene: {generator: room, seed: 1}
vehicles:
  - name: mav0
    type: kinematic
    trajectory:
      type: smooth_random
      box_min_world: [-2.5, -2.0, 1.3]
      box_max_world: [2.5, 1.0, 2.1]
      num_waypoints: 12
      min_step_m: 1.0
      speed_mps: 1.0
      min_segment_s: 1.5
      max_yaw_step_deg: 60
      max_acceleration_mps2: 2.5
      seed: 1
      excitation: {amplitude_m: 0.03, yaw_amplitude_deg: 3, frequency_hz: 0.7}
    sensors:
      cameras:
        - {name: cam0, preset: euroc_cam0, read_noise_sigma_dn: 1.0}
        - {name: cam1, preset: euroc_cam1, read_noise_sigma_dn: 1.0}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}

# The 50 g ultralight quadrotor of thesis ch. 3 surveying the floor scene on a lawnmower
# pattern at 1 m: a downward 160x120 camera at 60 Hz for optical flow, a 25 Hz sonar for the
# scale and the IMU for de-rotation. The rows cross textured patches, a low-texture mat and
# boxes (height steps under the sonar) depending on the scene seed.
name: floor_lawnmower
duration_s: 40
seed: 1
scene: {generator: floor, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ultralight_50g
    trajectory:
      type: lawnmower
      start_world: [-2.0, -1.5, 1.0]
      row_length_m: 4.0
      row_spacing_m: 1.0
      num_rows: 4
      speed_mps: 0.6
      yaw_deg: 0
    sensors:
      cameras:
        - {name: cam0, preset: downward_160x120, rate_hz: 60, read_noise_sigma_dn: 1.5}
      sonar: {rate_hz: 25, noise_sigma_m: 0.01, max_range_m: 4}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}

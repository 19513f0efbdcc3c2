# Thesis ch. 3 robustness: the 1 m square of ultralight_square.yaml with the camera dark for 1 s
# at the end of the second side, while the vehicle brakes for the corner (frames dropped by the
# pipeline): the filter coasts on the IMU and the AHRS, the VO restarts when frames return, and
# the flight goes on.
name: ultralight_blackout
duration_s: 30
seed: 1
scene: {generator: floor, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ultralight_50g
    start: {position: [-0.5, -0.5, 1.0], yaw_deg: 0, on_ground: false}
    sensors:
      cameras:
        - {name: cam0, preset: downward_160x120, rate_hz: 60, latency_s: 0.005,
           read_noise_sigma_dn: 1.5}
      sonar: {rate_hz: 25, noise_sigma_m: 0.01, max_range_m: 4}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}
flight:
  stop_after_complete_s: 2
  mission: {type: square, position: [0, 0], altitude_m: 1.0, side_m: 1.0, speed_mps: 0.5,
            acceptance_radius_m: 0.1, hold_time_s: 0.5}
  events:
    - {type: camera_blackout, start_s: 5.0, duration_s: 1.0}

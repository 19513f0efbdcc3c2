# Thesis ch. 3: the 50 g ultralight flies a 1 m square at 1 m altitude and 0.5 m/s on its own
# downward optical-flow estimate, holding 0.5 s within 10 cm (by its estimate) at each corner,
# and back to the first corner, where it starts in the air at rest.
name: ultralight_square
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

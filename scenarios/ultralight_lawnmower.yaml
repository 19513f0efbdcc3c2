# Thesis ch. 3: the 50 g ultralight sweeps a 3 x 2 m lawnmower pattern (five lanes 0.5 m apart)
# at 1 m and 0.5 m/s on its own downward optical-flow estimate: 17 m of flight, for the drift in
# % of the distance travelled.
name: ultralight_lawnmower
duration_s: 70
seed: 1
scene: {generator: floor, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ultralight_50g
    start: {position: [-1.5, -1.0, 1.0], yaw_deg: 0, on_ground: false}
    sensors:
      cameras:
        - {name: cam0, preset: downward_160x120, rate_hz: 60, latency_s: 0.005,
           read_noise_sigma_dn: 1.5}
      sonar: {rate_hz: 25, noise_sigma_m: 0.01, max_range_m: 4}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}
flight:
  stop_after_complete_s: 2
  mission: {type: lawnmower, position: [-1.5, -1.0], altitude_m: 1.0, length_m: 3.0,
            width_m: 2.0, lane_spacing_m: 0.5, speed_mps: 0.5, acceptance_radius_m: 0.1,
            hold_time_s: 0.3}

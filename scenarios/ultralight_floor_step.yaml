# Thesis ch. 3 robustness: the 50 g ultralight flies at 1 m and 0.5 m/s across a 20 cm floor
# step (a platform 1.2 m wide, scenes/floor_step.yaml) and back. The sonar sees the floor jump:
# the VO's sonar height re-bases to the new surface (the flow scale follows the true distance)
# and the filter moves its floor offset, so the altitude held stays 1 m above the start floor.
name: ultralight_floor_step
duration_s: 25
seed: 1
scene: {file: scenes/floor_step.yaml}
vehicles:
  - name: mav0
    type: quadrotor
    preset: ultralight_50g
    start: {position: [-1.5, 0, 1.0], yaw_deg: 0, on_ground: false}
    sensors:
      cameras:
        - {name: cam0, preset: downward_160x120, rate_hz: 60, latency_s: 0.005,
           read_noise_sigma_dn: 1.5}
      sonar: {rate_hz: 25, noise_sigma_m: 0.01, max_range_m: 4}
      imu: {rate_hz: 200}
      ground_truth: {rate_hz: 200}
flight:
  stop_after_complete_s: 2
  mission: {type: waypoints, points: [[1.5, 0, 1.0], [-1.5, 0, 1.0]], speed_mps: 0.5,
            acceptance_radius_m: 0.1, hold_time_s: 0.5}

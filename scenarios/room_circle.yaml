# The default scenario: an AR.Drone-2-like quadrotor flying two circles in the room with an
# EuRoC-like front camera (cam0 of the EuRoC MAV dataset: 752x480 at 20 Hz, radtan lens),
# a 200 Hz IMU (EuRoC ADIS16448 noise), a barometric altimeter, the AR.Drone's navdata and
# ground truth. The circle is flown by the onboard trajectory controller, looking outwards at
# the walls (sideways motion: parallax for monocular SLAM).
name: room_circle
duration_s: 20
seed: 1
scene: {generator: room, seed: 1, texel_scale: 1.0}
render_images: true
vehicles:
  - name: mav0
    type: quadrotor
    preset: ardrone2
    trajectory:
      type: circle
      center_world: [-0.5, -0.8, 1.5]
      radius_m: 1.5
      speed_mps: 1.0
      ramp_s: 2
      yaw: {mode: tangent, yaw_deg: -90}   # body x along the radius, outwards
      excitation: {amplitude_m: 0.05, yaw_amplitude_deg: 3, frequency_hz: 0.5}
    sensors:
      cameras:
        - {name: cam0, preset: euroc_cam0, read_noise_sigma_dn: 1.0}
      imu: {rate_hz: 200}
      altimeter: {rate_hz: 50}
      navdata: {rate_hz: 200}
      ground_truth: {rate_hz: 200}

# Three people walking in an open grass field, seen from a fixed-wing aircraft orbiting off-centre
# (the analogue of Video 1 in the paper). The default scenario of `skytrack run`.
#
# Geometry (first version, checked with a pinhole model of the stare camera; frame k is at
# t = (k - 1) / 2 s):
# - The aircraft orbits (-150, 0) at 350 m radius, 200 m up, starting west of the field
#   (initial_phase_deg -162) and passing closest to the field centre at t ~ 45 s (frame ~91):
#   slant range 534 m -> 283 m -> 351 m, so people are ~22 px tall at first and ~32 px at the
#   closest point, and the view turns through ~220 degrees (viewpoint change).
# - The camera stares at the field centre (0, 0) with a 10 degree HFOV: about 90 m x 100 m of
#   ground at first, about 50 m x 40 m at the closest point.
# - black_shirt starts on the left of the image and walks out of its left edge: out of view
#   frames 14-20 (simulated gt), back from frame 21, then walks towards the centre.
# - white_shirt starts on the right, drifts out of view as the footprint shrinks and turns
#   (frames 25-62 in the simulated gt) and is back from frame 63; it then joins hat (1.2 m apart from t = 54 s,
#   frame 109) and the two walk on as a group.
# - Events: motion blur at frames 39-41, an illumination and colour change from frame 57.
name: three_walkers_field
origin: {latitude_deg: 51.0751, longitude_deg: -1.7953, altitude_m: 120}
seed: 1
frame_rate_hz: 2
frame_count: 124
image: {width_px: 1280, height_px: 720}
terrain:
  kind: flat
  size_m: [400, 400]
  colour: [0.30, 0.45, 0.20]
  texture: grass
entities:
  - id: black_shirt
    kind: walker
    appearance:
      shirt: [0.03, 0.03, 0.03]
      trousers: [0.25, 0.30, 0.45]
      skin: [0.75, 0.57, 0.45]
      height_m: 1.80
      build: 1.05
    waypoints:
      - {position_m: [-8.8, 38.0], t_s: 0}
      - {position_m: [-11.9, 47.0], t_s: 6.4}
      - {position_m: [-12.7, 48.4], t_s: 7.9, pause_s: 2}
      - {position_m: [-12.0, 45.4], t_s: 11.9}
      - {position_m: [-9.2, 26.6], t_s: 25}
      - {position_m: [-0.3, 10.2], t_s: 40}
      - {position_m: [-7.6, 6.4], t_s: 50}
      - {position_m: [-16.3, -0.7], t_s: 61.5}
  - id: white_shirt
    kind: walker
    appearance:
      shirt: [0.92, 0.92, 0.90]
      trousers: [0.10, 0.10, 0.12]
      skin: [0.55, 0.40, 0.30]
      height_m: 1.72
    waypoints:
      - {position_m: [36.0, -14.3], t_s: 0}
      - {position_m: [44.9, -19.2], t_s: 13}
      - {position_m: [44.5, -7.6], t_s: 22}
      - {position_m: [31.7, -7.5], t_s: 31.5}
      - {position_m: [17.2, -1.7], t_s: 42}
      - {position_m: [3.1, 0.5], t_s: 54}
      - {position_m: [7.9, 6.7], t_s: 61.5}
  - id: hat
    kind: walker
    appearance:
      shirt: [0.70, 0.15, 0.12]
      trousers: [0.45, 0.38, 0.28]
      skin: [0.80, 0.62, 0.50]
      hat: true
      hat_colour: [0.85, 0.80, 0.60]
      height_m: 1.68
      build: 0.95
    waypoints:
      - {position_m: [-7.8, -1.8], t_s: 0}
      - {position_m: [-0.1, -8.2], t_s: 10}
      - {position_m: [8.7, -2.1], t_s: 20}
      - {position_m: [4.5, 7.2], t_s: 30}
      - {position_m: [-5.2, 4.9], t_s: 40}
      - {position_m: [-1.6, 2.7], t_s: 48}
      - {position_m: [1.9, 0.5], t_s: 54}
      - {position_m: [6.7, 6.7], t_s: 61.5}
platform:
  pattern: orbit
  centre_m: [-150, 0]
  radius_m: 350
  direction: counter_clockwise
  altitude_m: 200
  airspeed_mps: 22
  max_bank_deg: 35
  initial_phase_deg: -162
  wind: {speed_mps: 0, from_deg: 270}
gimbal:
  mode: stare
  stare_point_m: [0, 0, 0]
  slew_rate_dps: 60
  jitter_deg: 0.01
camera:
  hfov_deg: 10
detector:
  clutter_per_frame: 0.3
events:
  - {kind: motion_blur, first_frame: 39, last_frame: 41, blur_px: 9, blur_angle_deg: 20}
  - {kind: illumination, first_frame: 57, last_frame: 72, gain: 0.6, tint: [1.0, 0.9, 0.75]}
  - {kind: sensor_noise, first_frame: 1, last_frame: 124, noise_sigma: 2}

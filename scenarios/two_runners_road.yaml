# Two runners of near-identical look along a road, seen from a fixed-wing aircraft on a racetrack
# whose east turn circles them at the end (the analogue of Video 2 in the paper).
#
# Geometry (first version, checked with a pinhole model of a camera aimed at runner_a; frame k
# is at t = (k - 1) / 5 s):
# - The aircraft flies the south straight eastbound from (-500, -200), passes the runners at
#   t ~ 17 s and turns round the east end (centre (100, 50), radius 250 m) from t = 24 s: the
#   line of sight swings from north-east (behind the runners) through west (frame ~200) to
#   south-south-east at the end, about 270 degrees, most of it after frame 200.
# - The gimbal follows runner_a. HFOV 20 degrees at first (runners ~11 px tall at ~510 m), a
#   zoom-in to 12 degrees at t = 12-16 s and to 6 degrees at t = 24-30 s (~42 px tall).
# - runner_b, 4 m behind at the start, draws level with runner_a at t = 7 s (frame 36), 1 m
#   beside it along the line of sight: the boxes overlap (IoU 0.2-0.5, frames 32-39) and b is
#   partly hidden by a (visibility ~0.7). Afterwards it runs ~2 m ahead.
# - A car (target: false) drives east in the south lane and passes the runners at frame ~53.
# - The runners are out of view twice for about 10 frames, hidden (not in gt): behind the crown
#   of a big oak south of the road (frames 40-50; seen from the south-west) and behind a tower
#   block south of the road (frames 163-175; seen from the east-south-east). Simulated gt:
#   runner_a absent 40-50 and 165-175, runner_b 40-49 and 163-174.
# - The detector misses runner_b alone at frames 260-264 (a scripted detection gap).
# - A tree by the road (58, 6.5) can hide runner_a partly around frame 228, where the camera
#   also shakes (motion blur, frames 226-230).
name: two_runners_road
origin: {latitude_deg: 51.0712, longitude_deg: -1.8030, altitude_m: 110}
seed: 2
frame_rate_hz: 5
frame_count: 313
image: {width_px: 1280, height_px: 720}
terrain:
  kind: flat
  size_m: [800, 800]
  colour: [0.32, 0.46, 0.22]
  texture: grass
roads:
  - id: main_road
    points_m: [[-250, -5], [-100, 0], [100, 0], [300, 10]]
    width_m: 7
    colour: [0.24, 0.24, 0.26]
occluders:
  - {id: oak, kind: tree, position_m: [-77.4, -4.5], size_m: [9, 9, 14]}
  - {id: tower, kind: building, position_m: [41, -9], size_m: [10, 10, 26]}
  - {id: roadside_tree, kind: tree, position_m: [58, 6.5], size_m: [4, 4, 7],
     colour: [0.20, 0.40, 0.18]}
entities:
  - id: runner_a
    kind: runner
    appearance:
      shirt: [0.15, 0.35, 0.75]
      trousers: [0.08, 0.08, 0.10]
      skin: [0.78, 0.60, 0.48]
      height_m: 1.74
    waypoints:
      - {position_m: [-100, 2.0], t_s: 0}
      - {position_m: [-76.9, 2.0], t_s: 7}
      - {position_m: [-1.0, 2.0], t_s: 30}
      - {position_m: [53.0, 2.1], t_s: 45}
      - {position_m: [105.2, 2.0], t_s: 62.4}
  - id: runner_b
    kind: runner
    appearance:
      shirt: [0.17, 0.35, 0.72]
      trousers: [0.08, 0.08, 0.10]
      skin: [0.78, 0.60, 0.48]
      height_m: 1.76
    waypoints:
      - {position_m: [-104, 2.8], t_s: 0}
      - {position_m: [-76.1, 2.65], t_s: 7}
      - {position_m: [-58.4, 2.6], t_s: 12}
      - {position_m: [1.0, 2.6], t_s: 30}
      - {position_m: [55.0, 2.7], t_s: 45}
      - {position_m: [107.2, 2.6], t_s: 62.4}
  - id: car
    kind: vehicle
    target: false
    appearance:
      body: [0.10, 0.20, 0.60]
    speed_mps: 8
    waypoints:
      - {position_m: [-150, -1.75]}
      - {position_m: [100, -1.75]}
      - {position_m: [300, 8.25]}
platform:
  pattern: racetrack
  centre_m: [-300, 50]
  radius_m: 250
  direction: counter_clockwise
  racetrack_length_m: 800
  racetrack_heading_deg: 90
  altitude_m: 250
  airspeed_mps: 25
  max_bank_deg: 35
  initial_phase_deg: -128.66
  wind: {speed_mps: 0, from_deg: 270}
gimbal:
  mode: follow
  follow_entity: runner_a
  follow_lag_s: 0.5
  slew_rate_dps: 60
  jitter_deg: 0.01
camera:
  hfov_deg: 20
  zoom:
    - {t_s: 0, hfov_deg: 20}
    - {t_s: 12, hfov_deg: 20}
    - {t_s: 16, hfov_deg: 12}
    - {t_s: 24, hfov_deg: 12}
    - {t_s: 30, hfov_deg: 6}
  interpolation: smooth
detector:
  clutter_per_frame: 0.3
events:
  - {kind: detection_gap, first_frame: 260, last_frame: 264, entities: [runner_b]}
  - {kind: motion_blur, first_frame: 226, last_frame: 230, blur_px: 7, blur_angle_deg: 0}
  - {kind: sensor_noise, first_frame: 1, last_frame: 313, noise_sigma: 2}

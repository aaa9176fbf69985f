# Ten people crossing a field in two groups, seen from an orbiting fixed-wing aircraft: the
# tracker benchmark of the learned configurations (bench/learn), 10 targets per frame. Two of
# them (grey_a, grey_b) are dressed nearly alike. Frame k is at t = (k - 1) / 2 s.
name: ten_walkers_bench
origin: {latitude_deg: 51.0751, longitude_deg: -1.7953, altitude_m: 120}
seed: 3
frame_rate_hz: 2
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain:
  kind: flat
  size_m: [400, 400]
  colour: [0.30, 0.45, 0.20]
  texture: grass
entities:
  - id: red
    kind: walker
    appearance:
      shirt: [0.75, 0.10, 0.10]
      trousers: [0.10, 0.10, 0.15]
      height_m: 1.65
    waypoints:
      - {position_m: [-22.0, -16.0], t_s: 0}
      - {position_m: [22.0, -18.1], t_s: 29.5}
  - id: blue
    kind: walker
    appearance:
      shirt: [0.10, 0.20, 0.70]
      trousers: [0.40, 0.35, 0.25]
      height_m: 1.62
    waypoints:
      - {position_m: [22.0, -12.5], t_s: 0}
      - {position_m: [-22.0, -10.7], t_s: 29.5}
  - id: white
    kind: walker
    appearance:
      shirt: [0.90, 0.90, 0.85]
      trousers: [0.15, 0.15, 0.20]
      height_m: 1.71
    waypoints:
      - {position_m: [-22.0, -9.0], t_s: 0}
      - {position_m: [22.0, -8.6], t_s: 29.5}
  - id: black
    kind: walker
    appearance:
      shirt: [0.05, 0.05, 0.05]
      trousers: [0.25, 0.30, 0.45]
      height_m: 1.75
    waypoints:
      - {position_m: [22.0, -5.5], t_s: 0}
      - {position_m: [-22.0, -10.8], t_s: 29.5}
  - id: green
    kind: walker
    appearance:
      shirt: [0.20, 0.60, 0.20]
      trousers: [0.50, 0.45, 0.40]
      height_m: 1.73
    waypoints:
      - {position_m: [-22.0, -2.0], t_s: 0}
      - {position_m: [22.0, -7.6], t_s: 29.5}
  - id: yellow
    kind: walker
    appearance:
      shirt: [0.85, 0.70, 0.10]
      trousers: [0.10, 0.10, 0.10]
      height_m: 1.63
    waypoints:
      - {position_m: [22.0, 1.5], t_s: 0}
      - {position_m: [-22.0, -3.7], t_s: 29.5}
  - id: purple
    kind: walker
    appearance:
      shirt: [0.50, 0.20, 0.60]
      trousers: [0.60, 0.60, 0.60]
      height_m: 1.85
    waypoints:
      - {position_m: [-22.0, 5.0], t_s: 0}
      - {position_m: [22.0, 4.1], t_s: 29.5}
  - id: pink
    kind: walker
    appearance:
      shirt: [0.90, 0.50, 0.60]
      trousers: [0.20, 0.25, 0.40]
      height_m: 1.67
    waypoints:
      - {position_m: [22.0, 8.5], t_s: 0}
      - {position_m: [-22.0, 4.0], t_s: 29.5}
  - id: grey_a
    kind: walker
    appearance:
      shirt: [0.30, 0.30, 0.30]
      trousers: [0.10, 0.10, 0.12]
      height_m: 1.88
    waypoints:
      - {position_m: [-22.0, 12.0], t_s: 0}
      - {position_m: [22.0, 13.5], t_s: 29.5}
  - id: grey_b
    kind: walker
    appearance:
      shirt: [0.32, 0.30, 0.30]
      trousers: [0.12, 0.10, 0.10]
      height_m: 1.72
    waypoints:
      - {position_m: [22.0, 15.5], t_s: 0}
      - {position_m: [-22.0, 16.4], t_s: 29.5}
platform:
  pattern: orbit
  centre_m: [-150, 0]
  radius_m: 350
  direction: counter_clockwise
  altitude_m: 200
  airspeed_mps: 22
  max_bank_deg: 35
  initial_phase_deg: -170
gimbal:
  mode: stare
  stare_point_m: [0, 0, 0]
camera:
  hfov_deg: 12
detector:
  clutter_per_frame: 0.3

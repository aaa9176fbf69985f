# Edge case: zoom. Two walkers of different shirt colours walk east side by side, 4 m apart,
# seen from an aircraft on a straight, slow pass (12 m/s, 520 m slant range; no platform turn,
# the stare gimbal turning ~1.3 deg/s). The camera zooms in 3x (HFOV 9 -> 3 deg, t = 3-5 s,
# cosine ease; frames 18-26 above the 0.1/s rate) and back out (3 -> 9 deg, t = 7-8.5 s, frames
# 37-43): every box triples in size and its image velocity with it, then shrinks again, which a
# constant-velocity box model reads as a jump. The walkers stay in view throughout.
# events.csv: two zoom rows (in, then out) and nothing else.
name: edge_zoom
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 15
frame_rate_hz: 5
frame_count: 50
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: red_shirt
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-7, 2]}
      - {position_m: [9, 2]}
  - id: blue_shirt
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80], trousers: [0.50, 0.45, 0.35]}
    waypoints:
      - {position_m: [-7, -2]}
      - {position_m: [9, -2]}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera:
  hfov_deg: 9
  zoom:
    - {t_s: 0, hfov_deg: 9}
    - {t_s: 3, hfov_deg: 9}
    - {t_s: 5, hfov_deg: 3}
    - {t_s: 7, hfov_deg: 3}
    - {t_s: 8.5, hfov_deg: 9}
  interpolation: smooth
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

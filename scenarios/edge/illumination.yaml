# Edge case: illumination. Two walkers of different shirt colours walk east side by side, 4 m
# apart (their boxes never overlap), seen from an aircraft on a straight, slow pass (12 m/s,
# 520 m slant range; no platform turn, no zoom, the stare gimbal turning ~1.3 deg/s). From frame
# 20 to 34 a cloud darkens the image to 35 % with a blue cast, then the light comes back: the
# chips change colour and brightness while the kinematics stay easy. events.csv: one
# illumination row (20-34) and nothing else.
name: edge_illumination
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 12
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
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}
events:
  - {kind: illumination, first_frame: 20, last_frame: 34, gain: 0.35, tint: [0.8, 0.9, 1.3]}

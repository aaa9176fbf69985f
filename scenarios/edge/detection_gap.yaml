# Edge case: detection_gap. Two walkers cross the stared-at field in opposite directions, 6 m
# apart (their boxes never overlap), seen from an aircraft on a straight, slow pass (12 m/s,
# 520 m slant range; no platform turn, no zoom, the stare gimbal turning ~1.3 deg/s). The
# detector misses walker_a alone for 8 frames (1.6 s, frames 20-27) while walker_b stays
# detected: does the tracker coast through the gap and give walker_a its old id back?
# events.csv: one detection_gap row (20-27, entity 1) and nothing else.
name: edge_detection_gap
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 11
frame_rate_hz: 5
frame_count: 50
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: walker_a
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-7, 3]}
      - {position_m: [9, 3]}
  - id: walker_b
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80]}
    waypoints:
      - {position_m: [7, -3]}
      - {position_m: [-9, -3]}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}
events:
  - {kind: detection_gap, first_frame: 20, last_frame: 27, entities: [walker_a]}

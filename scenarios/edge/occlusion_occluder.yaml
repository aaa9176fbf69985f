# Edge case: occlusion by an occluder. red_shirt walks east behind a 4 m long, 4 m high wall
# that stands 4 m on the camera's side of its path; blue_shirt walks west 8 m farther north, in
# full view. Seen from an aircraft on a straight, slow pass (12 m/s, 520 m slant range; no
# platform turn, no zoom, the stare gimbal turning ~1.3 deg/s), red_shirt is hidden for about
# 3 s in the middle of the run and comes out on the other side of the wall. events.csv: one
# occlusion row (entity 1, by=occluder;occluder=wall) and nothing else.
name: edge_occlusion_occluder
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 18
frame_rate_hz: 5
frame_count: 50
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
occluders:
  - {id: wall, kind: wall, position_m: [0, -4], size_m: [4, 0.4, 4], colour: [0.55, 0.50, 0.45]}
entities:
  - id: red_shirt
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-7, 0]}
      - {position_m: [7, 0]}
  - id: blue_shirt
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80], trousers: [0.50, 0.45, 0.35]}
    waypoints:
      - {position_m: [7, 8]}
      - {position_m: [-7, 8]}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

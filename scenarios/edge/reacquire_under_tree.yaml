# Edge case: reacquire_under_tree. red_shirt (1.75 m) walks east at 1.05 m/s along a path 5.5 m
# north of a large tree's trunk, under the north edge of its crown (crown 14 m across, tree 11 m
# tall: over the path the crown's underside is at least 5.1 m up); blue_shirt walks west 17.5 m
# farther south, in full view. Seen from an aircraft on a straight, slow pass (12 m/s, 520 m
# slant range; no platform turn, no zoom, the stare gimbal turning ~1.3 deg/s), the crown hides
# red_shirt for 9 s in the middle of the run (visibility below 0.5 in frames 13-48, below the
# detector's 0.2 in 15-46, no pixel showing in frames 17-44: 28 frames, longer than the MHT's
# 20-frame miss limit), after 3 s in clear view, and it comes out on the other side, walking on,
# for the last 3 s. 4 frames/s, 60 frames (14.75 s). events.csv: one occlusion row (13-48,
# entity 1, by=occluder;occluder=oak) and nothing else.
name: edge_reacquire_under_tree
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 42
frame_rate_hz: 4
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
occluders:
  - {id: oak, kind: tree, position_m: [0, 0], size_m: [14, 14, 11], colour: [0.20, 0.40, 0.15]}
entities:
  - id: red_shirt
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 1.05
    waypoints:
      - {position_m: [-6.25, 5.5]}
      - {position_m: [15, 5.5]}
  - id: blue_shirt
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80], trousers: [0.50, 0.45, 0.35]}
    speed_mps: 1.0
    waypoints:
      - {position_m: [16, -12]}
      - {position_m: [-16, -12]}
platform:
  pattern: waypoints
  waypoints_m: [[-180, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, -3, 0]}
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

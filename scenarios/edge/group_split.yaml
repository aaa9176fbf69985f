# Edge case: a group that splits during a detection gap. Three walkers in red-ish shirts walk
# north abreast (1.2 m apart, away from the camera) for 4 s; then the left one turns north-west,
# the middle one keeps north and the right one turns north-east. The detector misses all three
# from frame 18 to 26 (t = 3.4-5.2 s), across the split at t = 4 s (frame 21): when detections
# return the three are up to 4 m from where constant-velocity predictions put them, and the
# tracker must hand the right id to each. Seen from an aircraft on a straight, slow pass
# (12 m/s, 520 m slant range; no platform turn, no zoom, the stare gimbal turning ~1.3 deg/s).
# events.csv: one detection_gap row (frames 18-26, all entities) and nothing else.
name: edge_group_split
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 25
frame_rate_hz: 5
frame_count: 50
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: left
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-1.2, -6], t_s: 0}
      - {position_m: [-1.2, -0.4], t_s: 4}
      - {position_m: [-8, 5], t_s: 10}
  - id: middle
    kind: walker
    appearance: {shirt: [0.75, 0.20, 0.15]}
    waypoints:
      - {position_m: [0, -6], t_s: 0}
      - {position_m: [0, -0.4], t_s: 4}
      - {position_m: [0, 8], t_s: 10}
  - id: right
    kind: walker
    appearance: {shirt: [0.85, 0.10, 0.12]}
    waypoints:
      - {position_m: [1.2, -6], t_s: 0}
      - {position_m: [1.2, -0.4], t_s: 4}
      - {position_m: [8, 5], t_s: 10}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}
events:
  - {kind: detection_gap, first_frame: 18, last_frame: 26}

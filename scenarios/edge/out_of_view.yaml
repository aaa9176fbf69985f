# Edge case: out_of_view. A runner runs east out of the image (the stare camera's 4 deg HFOV
# covers about +-18 m around the field centre), turns 8 m past the edge and runs back in; a
# walker strolls near the centre the whole time. Seen from an aircraft on a straight, slow pass
# (12 m/s, 520 m slant range; no platform turn, no zoom, the gimbal turning ~1.3 deg/s), the
# runner is out of view for about 4 s (~20 frames) and re-enters where it left, moving the other
# way. events.csv: one out_of_view row (entity 1) and nothing else.
name: edge_out_of_view
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 20
frame_rate_hz: 5
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: runner
    kind: runner
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [6, 2]}
      - {position_m: [26, 2]}
      - {position_m: [6, 2]}
  - id: blue_shirt
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80], trousers: [0.50, 0.45, 0.35]}
    waypoints:
      - {position_m: [-9, -2]}
      - {position_m: [9, -2]}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 4}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

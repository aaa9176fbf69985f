# Edge case: two entities crossing in the image (overlap). red_shirt walks east at 1.4 m/s and
# overtakes blue_shirt (blue shirt, light trousers: easy to tell apart), who walks the same way
# at 0.9 m/s 0.8 m farther from the camera: their boxes slide across each other for about a
# second (IoU up to ~0.56) around t = 6 s, then separate. Seen from an aircraft on a straight,
# slow pass (12 m/s, 520 m slant range; no platform turn, no zoom, the stare gimbal turning
# ~1.3 deg/s). events.csv: overlap rows of entities 1;2 only (the walking gait splits the
# overlap into two rows, frames 28-32 and 34).
name: edge_crossing
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 21
frame_rate_hz: 5
frame_count: 50
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: red_shirt
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-7, 0]}
      - {position_m: [9, 0]}
  - id: blue_shirt
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80], trousers: [0.50, 0.45, 0.35]}
    speed_mps: 0.9
    waypoints:
      - {position_m: [-4, 0.8]}
      - {position_m: [9, 0.8]}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

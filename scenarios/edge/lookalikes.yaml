# Edge case: look-alikes crossing. As crossing.yaml, but the two walkers are dressed alike
# (same shirt, trousers, skin, height and build): when one walker's box slides across the
# other's, only the motion says who is who; a visual comparator cannot help. events.csv:
# overlap rows of entities 1;2 only (frames 28-32 and 34).
name: edge_lookalikes
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 22
frame_rate_hz: 5
frame_count: 50
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: walker_a
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-7, 0]}
      - {position_m: [9, 0]}
  - id: walker_b
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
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

# Edge case: reacquire_lookalikes_return. Two walkers dressed alike (same shirt, trousers, skin,
# height and build, as in lookalikes.yaml) walk north side by side, 1.5 m apart (their boxes
# never overlap), across the stared-at field, seen from an aircraft on a straight, slow pass
# (12 m/s, 515-545 m slant range; no platform turn, no zoom). After 3.5 s in view the sensor
# operator looks away: the gimbal's aim point (aim keyframes) moves 90 m west in 1 s
# (t = 3-4 s) and comes back at t = 10.5-11.5 s: both walkers are out of view for about 8 s
# (frames 15-45: 31 frames, longer than the MHT's 20-frame miss limit) and come back together,
# 7 m farther north, still side by side, for the last 3.75 s: only where each was and how it
# moved say who is who. 4 frames/s, 60 frames (14.75 s). events.csv: one out_of_view row
# (15-45) for each of the two entities and nothing else.
name: edge_reacquire_lookalikes_return
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 44
frame_rate_hz: 4
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: walker_a
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 0.9
    waypoints:
      - {position_m: [-1.5, -7]}
      - {position_m: [-1.5, 7]}
  - id: walker_b
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 0.9
    waypoints:
      - {position_m: [0, -7]}
      - {position_m: [0, 7]}
platform:
  pattern: waypoints
  waypoints_m: [[-180, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal:
  mode: scripted
  script:
    - {t_s: 0, aim_m: [0, 0]}
    - {t_s: 3, aim_m: [0, 0]}
    - {t_s: 4, aim_m: [-90, 0]}
    - {t_s: 10.5, aim_m: [-90, 0]}
    - {t_s: 11.5, aim_m: [0, 0]}
camera: {hfov_deg: 5}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

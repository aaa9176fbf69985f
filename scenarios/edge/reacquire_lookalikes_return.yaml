# Edge case: reacquire_lookalikes_return. Two walkers dressed alike (same shirt, trousers, skin,
# height and build, as in lookalikes.yaml) walk north side by side, 1.5 m apart (their boxes
# never overlap), across the stared-at field, seen from an aircraft on a straight, slow pass
# (12 m/s, 515-545 m slant range; no platform turn, no zoom). The sensor operator looks away:
# the gimbal's aim point (aim keyframes) moves 90 m west in 1 s (t = 8-9 s) and comes back at
# t = 15.5-16.5 s: both walkers are out of view for about 8 s (frames 18-33) and come back
# together, 7 m farther north, still side by side: only where each was and how it moved say
# who is who. 2 frames/s, 60 frames (29.5 s). events.csv: one out_of_view row for each of
# the two entities and nothing else.
name: edge_reacquire_lookalikes_return
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 44
frame_rate_hz: 2
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: walker_a
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 0.9
    waypoints:
      - {position_m: [-1.5, -14]}
      - {position_m: [-1.5, 14]}
  - id: walker_b
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 0.9
    waypoints:
      - {position_m: [0, -14]}
      - {position_m: [0, 14]}
platform:
  pattern: waypoints
  waypoints_m: [[-180, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal:
  mode: scripted
  script:
    - {t_s: 0, aim_m: [0, 0]}
    - {t_s: 8, aim_m: [0, 0]}
    - {t_s: 9, aim_m: [-90, 0]}
    - {t_s: 15.5, aim_m: [-90, 0]}
    - {t_s: 16.5, aim_m: [0, 0]}
camera: {hfov_deg: 5}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

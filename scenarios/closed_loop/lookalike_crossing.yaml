# Closed loop: a look-alike crosses the designated target. walker_a (designated) walks east;
# walker_b, dressed alike (same shirt, trousers, height and build), walks north-east across its
# path and passes within half a metre of it 12 s into the run, then both walk on, 8 m apart after
# 10 s more. The aircraft flies a 350 m orbit at 250 m (36 deg depression). Each configuration's
# own tracks steer the camera and zoom: through the crossing only the motion tells the two
# apart, and a track that switches to walker_b takes the camera with it (does the camera follow
# the wrong one?). A third walker in grey is a distractor. 5 frames/s, 200 frames (40 s).
name: closed_loop_lookalike_crossing
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 28
frame_rate_hz: 5
frame_count: 200
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [1000, 1000], texture: grass}
entities:
  - id: walker_a
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 1.3
    waypoints:
      - {position_m: [-16, 0]}
      - {position_m: [36, 0]}
  - id: walker_b
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 1.3
    waypoints:
      - {position_m: [-11, -11]}
      - {position_m: [0, 0]}
      - {position_m: [11, 11]}
      - {position_m: [11, 30]}
  - id: grey
    kind: walker
    appearance: {shirt: [0.50, 0.50, 0.50], trousers: [0.30, 0.30, 0.30]}
    speed_mps: 1.1
    waypoints:
      - {position_m: [20, -15]}
      - {position_m: [-20, -15]}
platform:
  pattern: orbit
  centre_m: [0, 0]
  radius_m: 350
  altitude_m: 250
  airspeed_mps: 20
  initial_phase_deg: 250
gimbal:
  mode: track
  designate: walker_a
  stare_point_m: [-16, 0, 0]
  slew_rate_dps: 30
camera: {hfov_deg: 8}
detector: {pd_max: 0.95, area_half_px2: 20, clutter_per_frame: 0.3}

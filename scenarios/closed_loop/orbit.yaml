# Closed loop: a walker followed through a 2-minute orbit. red_shirt walks a 30 m x 24 m loop
# (1.3 m/s, 83 s a lap) whose north side passes under an oak's crown (hidden from above for a
# few seconds each lap) and whose south side runs 4 m north of a 9 m tall building, which hides
# the walker from the part of the orbit south of it. A second walker (blue) walks across the
# square. The aircraft orbits at 450 m radius, 300 m up (34 deg depression), 22 m/s: 129 s per
# orbit, so every side of the occluders is seen once. The gimbal is in track mode: the operator
# designates red_shirt at its first detection, and each configuration's own tracks steer the
# camera and the zoom (docs/closed_loop.md). 4 frames/s, 480 frames (120 s).
name: closed_loop_orbit
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 27
frame_rate_hz: 4
frame_count: 480
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [1200, 1200], texture: grass}
occluders:
  - {id: oak, kind: tree, position_m: [0, 14], size_m: [12, 12, 10], colour: [0.20, 0.40, 0.15]}
  - {id: barn, kind: building, position_m: [0, -18], size_m: [14, 6, 9]}
entities:
  - id: red_shirt
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 1.3
    loop: true
    waypoints:
      - {position_m: [15, 10]}
      - {position_m: [15, -12]}
      - {position_m: [-15, -12]}
      - {position_m: [-15, 10]}
  - id: blue_shirt
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80], trousers: [0.50, 0.45, 0.35]}
    speed_mps: 1.0
    waypoints:
      - {position_m: [-30, -2]}
      - {position_m: [30, 2]}
      - {position_m: [-30, 0]}
platform:
  pattern: orbit
  centre_m: [0, 0]
  radius_m: 450
  altitude_m: 300
  airspeed_mps: 22
gimbal:
  mode: track
  designate: red_shirt
  stare_point_m: [15, 10, 0]
  slew_rate_dps: 30
camera: {hfov_deg: 8}
detector: {pd_max: 0.95, area_half_px2: 20, clutter_per_frame: 0.3}

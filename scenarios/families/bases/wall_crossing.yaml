# A walker passes behind a wall, seen from an aircraft flying straight towards the scene: the base
# scenario of scenarios/families/wall_crossing.yaml, which varies the wall's length (how long the
# walker is hidden) and its position along the path.
#
# Geometry: the aircraft flies north from (0, -1500) at 300 m (slant range 1530 m -> 900 m over
# the 30 s; the line of sight stays within a few degrees of north, 11-18 degrees below the
# horizon). The walker walks east along north_m = 3, 42 m at 1.4 m/s (150 frames at 5 Hz); the
# wall (3 m high, 0.4 m thick) stands along north_m = 0 between the walker and the camera, so the
# walker is hidden while behind it: for an 8 m wall about 6 s (frames ~ 47-75). The gimbal
# follows the walker with a 2 degree HFOV (the walker ~25 px tall at 640x360).
name: wall_crossing
origin: {latitude_deg: 51.0751, longitude_deg: -1.7953, altitude_m: 120}
seed: 1
frame_rate_hz: 5
frame_count: 150
image: {width_px: 1280, height_px: 720}
occluders:
  - {id: wall, kind: wall, position_m: [0, 0], yaw_deg: 0, size_m: [8, 0.4, 3]}
entities:
  - id: walker
    kind: walker
    appearance: {shirt: [0.15, 0.35, 0.75], trousers: [0.25, 0.22, 0.20]}
    waypoints:
      - {position_m: [-21, 3]}
      - {position_m: [21, 3]}
platform:
  pattern: waypoints
  waypoints_m: [[0, -1500, 300], [0, 200, 300]]
  airspeed_mps: 22
gimbal: {mode: follow, follow_entity: walker, follow_lag_s: 0.5}
camera: {hfov_deg: 2}
detector: {clutter_per_frame: 0.3, area_half_px2: 20}

# One walker crossing an open field, followed by the gimbal, whose detections stop for a while:
# events[0] is a detection gap from frame 31 (t = 6 s). The base scenario of
# scenarios/families/walker_gap.yaml, which varies the gap's length (and the clutter).
#
# Geometry: the aircraft orbits the field centre at 300 m radius, 200 m up (slant range ~360 m);
# the gimbal follows the walker with an 8 degree HFOV (about 50 m of ground across the image),
# so the walker stays near the image centre, ~25 px tall at 1280x720 (~12 px at the sweeps'
# 640x360). The walker walks 27 m east-north-east at 1.4 m/s over the 20 s (100 frames at 5 Hz);
# nothing else moves, so an identity switch can only come from the gap (or from clutter).
name: walker_gap
origin: {latitude_deg: 51.0751, longitude_deg: -1.7953, altitude_m: 120}
seed: 1
frame_rate_hz: 5
frame_count: 100
image: {width_px: 1280, height_px: 720}
entities:
  - id: walker
    kind: walker
    appearance: {shirt: [0.80, 0.20, 0.10], trousers: [0.20, 0.20, 0.30]}
    waypoints:
      - {position_m: [-12, -4]}
      - {position_m: [14, 4]}
platform:
  pattern: orbit
  centre_m: [0, 0]
  radius_m: 300
  altitude_m: 200
  airspeed_mps: 22
gimbal: {mode: follow, follow_entity: walker, follow_lag_s: 0.5}
camera: {hfov_deg: 4}
detector: {clutter_per_frame: 0.3, area_half_px2: 20}
events:
  - {kind: detection_gap, first_frame: 31, last_frame: 40, entities: [walker]}

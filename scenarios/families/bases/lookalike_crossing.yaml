# Two walkers of similar look cross paths in an open field: the base scenario of
# scenarios/families/lookalike_crossing.yaml, which varies the angle between their paths and the
# colour distance between their shirts.
#
# Geometry: walker a walks east along north_m = 0 and walker b north along east_m = 0, both
# from 14 m before the crossing point (0, 0) at 1.4 m/s, so they meet there at t = 10 s (frame 51)
# and their boxes overlap for a few frames around it. The camera stares at the crossing with a
# 5 degree HFOV from an orbit of 300 m radius, 200 m up (about 30 m of ground across the image).
# Shirts: a red, b blue (linear-RGB distance 0.57).
name: lookalike_crossing
origin: {latitude_deg: 51.0751, longitude_deg: -1.7953, altitude_m: 120}
seed: 1
frame_rate_hz: 5
frame_count: 100
image: {width_px: 1280, height_px: 720}
entities:
  - id: a
    kind: walker
    appearance: {shirt: [0.60, 0.20, 0.20], trousers: [0.20, 0.20, 0.25]}
    waypoints: [{position_m: [-14, 0]}, {position_m: [14, 0]}]
  - id: b
    kind: walker
    appearance: {shirt: [0.20, 0.20, 0.60], trousers: [0.20, 0.20, 0.25]}
    waypoints: [{position_m: [0, -14]}, {position_m: [0, 14]}]
platform: {pattern: orbit, centre_m: [0, 0], radius_m: 300, altitude_m: 200, airspeed_mps: 22}
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 5}
detector: {clutter_per_frame: 0.3, area_half_px2: 20}

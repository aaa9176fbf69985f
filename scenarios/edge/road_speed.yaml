# Edge case: road speed. Two cars drive east on a straight road in parallel lanes 8 m apart, at
# 25 and 28 m/s (90 and 100 km/h; the suite's other cars drive at 8-11 m/s), filmed at 10
# frames/s: 2.5-2.8 m between frames, more than a car's width. The gimbal follows the slower car
# from an aircraft on a straight pass beside the road (30 m/s, 250 m up, ~500 m slant range; no
# platform turn, no zoom). Does a track start at all when the target moves several of its own
# widths between its first two detections? events.csv: nothing.
name: edge_road_speed
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 32
frame_rate_hz: 10
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [1200, 800], texture: grass}
roads: [{id: road, points_m: [[-500, 0], [500, 0]], width_m: 16}]
entities:
  - id: car_slow
    kind: vehicle
    appearance: {body: [0.70, 0.10, 0.10]}
    speed_mps: 25
    waypoints:
      - {position_m: [-80, -4]}
      - {position_m: [450, -4]}
  - id: car_fast
    kind: vehicle
    appearance: {body: [0.80, 0.80, 0.80]}
    speed_mps: 28
    waypoints:
      - {position_m: [-70, 4]}
      - {position_m: [450, 4]}
platform:
  pattern: waypoints
  waypoints_m: [[-300, -420, 250], [900, -420, 250]]
  airspeed_mps: 30
gimbal: {mode: follow, follow_entity: car_slow, follow_lag_s: 0.5}
camera: {hfov_deg: 8}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

# Edge case: a convoy overtaken. Three cars drive east in convoy (8 m/s, 9 m apart, nose to
# nose; painted red, blue, green), and a fourth, silver car overtakes them at 11 m/s in the next
# lane, 2.2 m farther from the camera, passing one convoy car after the other. The gimbal
# follows the convoy's leader from an aircraft on a straight, slow, low pass (12 m/s, 120 m up,
# 470 m slant range, looking down at 15 deg so the two lanes overlap in the image; no platform
# turn, no zoom). events.csv: an overlap row of the overtaker (entity 4) with each convoy car
# in turn (3, 2, 1), each with the partial occlusion of the overtaker that comes with it, and
# nothing else.
name: edge_convoy_overtake
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 24
frame_rate_hz: 5
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: leader
    kind: vehicle
    appearance: {body: [0.70, 0.10, 0.10]}
    speed_mps: 8
    waypoints:
      - {position_m: [-22, 0]}
      - {position_m: [300, 0]}
  - id: second
    kind: vehicle
    appearance: {body: [0.15, 0.25, 0.70]}
    follow: {entity: leader, offset_m: [-9, 0]}
  - id: third
    kind: vehicle
    appearance: {body: [0.20, 0.55, 0.25]}
    follow: {entity: second, offset_m: [-9, 0]}
  - id: overtaker
    kind: vehicle
    appearance: {body: [0.80, 0.80, 0.80]}
    speed_mps: 11
    waypoints:
      - {position_m: [-45, 2.2]}
      - {position_m: [300, 2.2]}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 120], [600, -450, 120]]
  airspeed_mps: 12
gimbal: {mode: follow, follow_entity: leader, follow_lag_s: 0.5}
camera: {hfov_deg: 8}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

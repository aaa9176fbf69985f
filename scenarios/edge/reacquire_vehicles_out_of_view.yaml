# Edge case: reacquire_vehicles_out_of_view. Two cars drive east on a straight road in parallel
# lanes 8 m apart, at 25 and 27 m/s (90 and 97 km/h; the faster one 10 m ahead, pulling away),
# seen from an aircraft on a straight pass beside the road (30 m/s, 250 m up, 510-525 m slant
# range; no platform turn, no zoom). The sensor operator follows them (aim keyframes moving
# with the pair at 26 m/s), looks away at a field 140 m north of the road (t = 4-5 s, drifting
# east while there), looks back at t = 10.25-11.75 s and picks the cars up again about 180 m
# farther on, where they are by then: out of view in frames 19-46 (car_slow) and 19-45
# (car_fast), about 7 s. 4 frames/s, 60 frames (14.75 s). events.csv: one out_of_view row
# for each car and nothing else.
name: edge_reacquire_vehicles_out_of_view
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 43
frame_rate_hz: 4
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
      - {position_m: [-110, -4]}
      - {position_m: [450, -4]}
  - id: car_fast
    kind: vehicle
    appearance: {body: [0.80, 0.80, 0.80]}
    speed_mps: 27
    waypoints:
      - {position_m: [-100, 4]}
      - {position_m: [450, 4]}
platform:
  pattern: waypoints
  waypoints_m: [[-300, -420, 250], [900, -420, 250]]
  airspeed_mps: 30
gimbal:
  mode: scripted
  script:
    - {t_s: 0, aim_m: [-105, 0]}
    - {t_s: 4, aim_m: [-1, 0]}
    - {t_s: 5, aim_m: [30, 140]}
    - {t_s: 10.25, aim_m: [150, 140]}
    - {t_s: 11.75, aim_m: [200.5, 0]}
    - {t_s: 15, aim_m: [285, 0]}
camera: {hfov_deg: 8}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

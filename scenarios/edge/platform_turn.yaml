# Edge case: platform_turn. Two people stroll east side by side (0.5 m/s, 4 m apart) while the
# aircraft (12 m/s, banking at most 8 deg) flies east, turns 90 deg left at a waypoint corner
# and flies on north towards them; the stare gimbal keeps the field centre in view. During the
# turn (frames 15-42, ~14 s at 6.6 deg/s) the image rotates with the bank and the line of sight
# swings through 90 deg of azimuth, so the boxes drift and turn in the image in a way a
# constant-velocity box model does not expect. 2 frames/s (a slow roll-in per frame keeps the
# gimbal's counter-rotation under the gimbal_slew threshold). events.csv: one platform_turn
# row and nothing else.
name: edge_platform_turn
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 23
frame_rate_hz: 2
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: red_shirt
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-8, 2]}
      - {position_m: [10, 2]}
    speed_mps: 0.5
  - id: blue_shirt
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80], trousers: [0.50, 0.45, 0.35]}
    waypoints:
      - {position_m: [-8, -2]}
      - {position_m: [10, -2]}
    speed_mps: 0.5
platform:
  pattern: waypoints
  waypoints_m: [[-240, -450, 250], [-60, -450, 250], [-60, 1000, 250]]
  airspeed_mps: 12
  max_bank_deg: 8
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

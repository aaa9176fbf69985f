# Closed loop: a car at road speed with a zoom-in. car_red (designated) drives east at 22 m/s
# (79 km/h) on a straight road; a white car overtakes it in the other lane at 26 m/s and a third
# car drives west. The camera starts wide (20 deg field of view, the car ~14 px long at 640x360)
# and the controller zooms in until the car's box is 40-80 px tall, so the view narrows while
# the car moves more than its own length between frames (10 frames/s). The aircraft flies
# parallel to the road, 400 m south, 250 m up, at 30 m/s: slower than the cars, so the gimbal
# pans all the way. 10 frames/s, 150 frames (15 s).
name: closed_loop_road_zoom
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 29
frame_rate_hz: 10
frame_count: 150
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [1400, 900], texture: grass}
roads: [{id: road, points_m: [[-650, 0], [650, 0]], width_m: 16}]
entities:
  - id: car_red
    kind: vehicle
    appearance: {body: [0.70, 0.10, 0.10]}
    speed_mps: 22
    waypoints:
      - {position_m: [-160, -4]}
      - {position_m: [600, -4]}
  - id: car_white
    kind: vehicle
    appearance: {body: [0.85, 0.85, 0.85]}
    speed_mps: 26
    waypoints:
      - {position_m: [-190, 4]}
      - {position_m: [600, 4]}
  - id: car_blue
    kind: vehicle
    appearance: {body: [0.15, 0.25, 0.70]}
    speed_mps: 15
    waypoints:
      - {position_m: [300, 4]}
      - {position_m: [-600, 4]}
platform:
  pattern: waypoints
  waypoints_m: [[-300, -400, 250], [900, -400, 250]]
  airspeed_mps: 30
gimbal:
  mode: track
  designate: car_red
  stare_point_m: [-160, -4, 0]
  slew_rate_dps: 30
camera: {hfov_deg: 20}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

# Edge case: reacquire_slew_away. Three walkers in different clothes stroll slowly across the
# stared-at field (0.7-0.8 m/s, never closer than 6 m), seen from an aircraft on a straight,
# slow pass (12 m/s, 515-545 m slant range; no platform turn). After 3 s in view the sensor
# operator looks away: the gimbal's aim point (aim keyframes) moves 90 m east to an empty part
# of the field in 1 s (t = 3-4 s), the camera zooms out meanwhile (HFOV 5 -> 7 deg, t = 6-8 s,
# cosine ease), and at t = 10.5-11.5 s the aim point comes back to the field centre: every
# walker is out of view for about 8 s (frames 14-45, 15-45 and 14-46: 31-33 frames, longer than
# the MHT's 20-frame miss limit) and returns about 30 % smaller in the image, a few metres from
# where it left, for the last 3.5 s. 4 frames/s, 60 frames (14.75 s). events.csv: one
# out_of_view row for each of the three entities and one zoom row (out, frames 27-32), nothing
# else.
name: edge_reacquire_slew_away
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 41
frame_rate_hz: 4
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: red_shirt
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    speed_mps: 0.8
    waypoints:
      - {position_m: [-6, 5]}
      - {position_m: [6, 5]}
  - id: blue_shirt
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80], trousers: [0.50, 0.45, 0.35]}
    speed_mps: 0.8
    waypoints:
      - {position_m: [6, -4]}
      - {position_m: [-6, -4]}
  - id: green_shirt
    kind: walker
    appearance: {shirt: [0.15, 0.60, 0.20], hat: true}
    speed_mps: 0.7
    waypoints:
      - {position_m: [-12, -9]}
      - {position_m: [-12, 2]}
platform:
  pattern: waypoints
  waypoints_m: [[-180, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal:
  mode: scripted
  script:
    - {t_s: 0, aim_m: [0, 0]}
    - {t_s: 3, aim_m: [0, 0]}
    - {t_s: 4, aim_m: [90, 0]}
    - {t_s: 10.5, aim_m: [90, 0]}
    - {t_s: 11.5, aim_m: [0, 0]}
camera:
  hfov_deg: 5
  zoom:
    - {t_s: 0, hfov_deg: 5}
    - {t_s: 6, hfov_deg: 5}
    - {t_s: 8, hfov_deg: 7}
  interpolation: smooth
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

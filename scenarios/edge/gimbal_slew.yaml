# Edge case: gimbal_slew. Two walkers cross the field in opposite directions, 4 m apart (their
# boxes never overlap), seen from an aircraft on a straight, slow pass (12 m/s, 520 m slant
# range; no platform turn, no zoom). The gimbal is scripted to follow the field centre (pan
# -85.4 -> -94.6 deg from the nose, tilt -29 deg) except that at t = 2.0 s it slews 3 deg to the
# side in one frame (30 deg/s), holds, and slews back at t = 3.5 s: every box jumps about 240 px
# (at 640 px) sideways and back while staying in view. 10 frames/s. events.csv: two gimbal_slew
# rows (away, back) and nothing else.
name: edge_gimbal_slew
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 17
frame_rate_hz: 10
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: walker_a
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-4, 2]}
      - {position_m: [4, 2]}
  - id: walker_b
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80]}
    waypoints:
      - {position_m: [4, -2]}
      - {position_m: [-4, -2]}
platform:
  pattern: waypoints
  waypoints_m: [[-36, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal:
  mode: scripted
  script:
    - {t_s: 0, pan_deg: -85.43, tilt_deg: -29.0}
    - {t_s: 2.0, pan_deg: -88.48, tilt_deg: -29.0}
    - {t_s: 2.1, pan_deg: -85.63, tilt_deg: -29.0}
    - {t_s: 3.5, pan_deg: -87.76, tilt_deg: -29.0}
    - {t_s: 3.6, pan_deg: -90.91, tilt_deg: -29.0}
    - {t_s: 6.0, pan_deg: -94.57, tilt_deg: -29.0}
camera: {hfov_deg: 8}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

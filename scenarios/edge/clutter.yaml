# Edge case: clutter. Two walkers cross the stared-at field in opposite directions, 6 m apart
# (their boxes never overlap), seen from an aircraft on a straight, slow pass (12 m/s, 520 m
# slant range; no platform turn, no zoom, the stare gimbal turning ~1.3 deg/s), at 2 frames/s
# for 30 s, while the detector makes 4 false alarms per frame (20 times the suite's 0.2), boxes
# of about 40 px with a lower score. Do tracks started on false alarms die, or feed on further
# false alarms near them (bare ground looks like bare ground to an appearance model)?
# events.csv: nothing (false alarms are not an event kind; the scores show it).
name: edge_clutter
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 31
frame_rate_hz: 2
frame_count: 60
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: walker_a
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [-20, 3]}
      - {position_m: [22, 3]}
  - id: walker_b
    kind: walker
    appearance: {shirt: [0.10, 0.25, 0.80]}
    waypoints:
      - {position_m: [20, -3]}
      - {position_m: [-22, -3]}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 4, clutter_size_px: 40}

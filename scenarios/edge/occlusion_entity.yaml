# Edge case: occlusion by another entity. A person stands in the field while a truck (a target
# too, class 3) drives east 3 m in front of them on the camera's side at 5 m/s: for about a
# second the truck hides the person completely, whose box lies inside the truck's (IoU far below
# the overlap threshold). Seen from an aircraft on a straight, slow pass (12 m/s, 520 m slant
# range; no platform turn, no zoom, the stare gimbal turning ~1.3 deg/s). Also scores the two
# classes apart (per-class scores). events.csv: one occlusion row (entity 1,
# by=entity;occluding_entity=2) and nothing else.
name: edge_occlusion_entity
origin: {latitude_deg: 51.0700, longitude_deg: -1.8000, altitude_m: 100}
seed: 19
frame_rate_hz: 5
frame_count: 50
image: {width_px: 1280, height_px: 720}
terrain: {kind: flat, size_m: [800, 800], texture: grass}
entities:
  - id: bystander
    kind: walker
    appearance: {shirt: [0.80, 0.15, 0.10]}
    waypoints:
      - {position_m: [0, 0]}
  - id: truck
    kind: vehicle
    mesh: truck.gltf
    appearance: {body: [0.85, 0.85, 0.80]}
    speed_mps: 5
    waypoints:
      - {position_m: [-22, -3]}
      - {position_m: [30, -3]}
platform:
  pattern: waypoints
  waypoints_m: [[-60, -450, 250], [600, -450, 250]]
  airspeed_mps: 12
gimbal: {mode: stare, stare_point_m: [0, 0, 0]}
camera: {hfov_deg: 6}
detector: {pd_max: 0.98, area_half_px2: 8, clutter_per_frame: 0.2}

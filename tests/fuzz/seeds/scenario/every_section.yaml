origin: {latitude_deg: 51.5, longitude_deg: -1.25}
entities:
  - id: a
    kind: runner
    appearance: {height_m: 1.8, shirt: [0.1, 0.2, 0.3]}
    waypoints:
      - {position_m: [0, 0], t_s: 0}
      - {position_m: [10, 5], t_s: 8, pause_s: 1}
  - id: b
    follow: {entity: a, offset_m: [1, 1]}
occluders: [{id: o, kind: wall, position_m: [5, 5]}]
roads: [{id: r, points_m: [[0, 0], [9, 9]]}]
gimbal: {mode: scripted, script: [{t_s: 0, pan_deg: 10}]}
camera: {zoom: [{t_s: 0, hfov_deg: 20}, {t_s: 5, hfov_deg: 10}]}
events: [{kind: illumination, first_frame: 1, last_frame: 2, gain: 0.5, tint: [1, 0.9, 0.8]}]
name: "quoted \u00e9 \t name"

# Do two look-alike walkers keep their identities where their paths cross? The base
# (bases/lookalike_crossing.yaml) has walkers a and b crossing at right angles; this family
# varies the crossing angle (b's path turned about the crossing point; 0 = side by side, 180 =
# head on) and how different b's shirt is from a's (linear-RGB distance; 0 = identical).
# Monte Carlo: skytrack sweep scenarios/families/lookalike_crossing.yaml --samples 32 --out DIR
family: lookalike_crossing
base: bases/lookalike_crossing.yaml
run: {width_px: 640, height_px: 360, trackers: [greedy-ekf, mht-ekf, mht-ekf-ssd, mht-geoekf-ssd]}
vary:
  - {knob: crossing_angle_deg, entities: [a, b], range: {min: 10, max: 170}}
  - {knob: colour_distance, entities: [a, b], part: shirt, range: {min: 0, max: 0.5, step: 0.1}}
  - {path: seed, range: {min: 1, max: 1000}}

# How long can a walker stay hidden behind an occluder before a configuration loses its identity?
# The base (bases/wall_crossing.yaml) has one walker passing behind a wall; this family varies the
# wall's length (1 to 30 m: hidden for about 0.7 s to 21 s) and its position along the path.
# Breaking point (README): skytrack sweep scenarios/families/wall_crossing.yaml
#   --search wall_length_m --target 'IDSW<=0' --out runs/wall_crossing_search
family: wall_crossing
base: bases/wall_crossing.yaml
run: {width_px: 640, height_px: 360}         # every registered configuration
vary:
  - {name: wall_length_m, path: "occluders[0].size_m[0]", range: {min: 1, max: 30, step: 1}}
  - {name: wall_east_m, path: "occluders[0].position_m[0]", range: {min: -5, max: 5}}

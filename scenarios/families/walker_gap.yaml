# How long can a walker's detections stop before a configuration loses its identity?
# The base (bases/walker_gap.yaml) has one walker followed by the gimbal and a detection gap from
# frame 31; this family varies the gap's length (1 to 60 frames at 5 Hz: 0.2 s to 12 s) and the
# clutter rate. Breaking point (README): skytrack sweep scenarios/families/walker_gap.yaml
#   --search gap_frames --target 'IDSW<=0' --out runs/walker_gap_search
family: walker_gap
base: bases/walker_gap.yaml
run: {width_px: 640, height_px: 360}         # every registered configuration
vary:
  - {name: gap_frames, knob: gap_length_frames, event: 0, range: {min: 1, max: 60, step: 1}}
  - {name: clutter, path: detector.clutter_per_frame, choices: [0, 0.3, 1, 3]}

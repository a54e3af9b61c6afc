# The paper's experiment (Tabib et al., Sect. IV) on the bundled office scene: the CMI+MI
# strategy for 10 minutes of simulated flight. Every key not set here has its default in
# code; `mmexplore validate` prints them all, configs/README.md documents them.
scene:
  mesh: ../scenes/office.ply                       # relative to this file
  heat_sources_file: ../scenes/office.sources.yaml  # the people and heat sources of the mesh
planner:
  strategy: cmi_mi
feasibility:
  z_min: 0.33   # Sect. IV-A: motion constrained to 0.33 - 3.0 m ...
  z_max: 2.2    # ... but the office's ceiling is at 2.8 m: keep the vehicle 0.6 m below it
  safety_margin: 0.05        # keeps the vehicle off surfaces it is already next to (0: crashes seen)
  unknown_is_blocked: true   # fly through observed free space only (no crash into unseen walls)
run:
  seed: 1
  duration: 600
  start_position: [1.0, 2.5, 1.2]
  start_yaw_deg: 0

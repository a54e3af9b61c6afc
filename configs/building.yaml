# The bundled building (scenes/building.ply, make_scene --scene building): one floor of
# 20 x 12 x 2.8 m, seven rooms on a central corridor, five people and three warm objects
# (scenes/README.md has the layout). The CMI+MI strategy for 10 minutes of simulated flight,
# starting in the middle of the corridor. Every key not set here has its default in code;
# `mmexplore validate` prints them all, configs/README.md documents them.
scene:
  mesh: ../scenes/building.ply                       # relative to this file
  heat_sources_file: ../scenes/building.sources.yaml  # the people and heat sources of the mesh
planner:
  strategy: cmi_mi
feasibility:
  z_min: 0.33   # Sect. IV-A: motion constrained to 0.33 - 3.0 m ...
  z_max: 2.2    # ... but the ceiling is at 2.8 m: keep the vehicle 0.6 m below it
run:
  seed: 1
  duration: 600
  start_position: [10.0, 6.0, 1.2]  # corridor centre line, 0.9 m from both corridor walls
  start_yaw_deg: 0                  # facing east along the corridor

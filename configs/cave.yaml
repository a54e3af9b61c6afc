# A procedural cave (scenes/cave.ply, `make_scene --scene cave`, seed 1; every build writes
# it, target cave_scene, it is not committed): rock tunnels 2.8-4.4 m wide (nominal, at the
# floor) on a random network of 25
# junctions over ~80 x 80 m, crowns 2.7-3.5 m high, an uneven floor (+-0.12 m), five people
# and a warm generator along the tunnels (scenes/README.md). A stand-in for the scanned
# subterranean tiles and mines planners are flown in: large, no straight walls, most of it far
# from the take-off. The CMI+MI strategy for 10 minutes from the south-west chamber. Every key
# not set here has its default in code; configs/README.md documents them.
scene:
  mesh: ../scenes/cave.ply                       # relative to this file
  heat_sources_file: ../scenes/cave.sources.yaml  # the people and the generator of the mesh
planner:
  strategy: cmi_mi
feasibility:
  z_min: 0.33   # Sect. IV-A: motion constrained to 0.33 - 3.0 m ...
  z_max: 2.0    # ... under crowns from 2.7 m, lower towards the walls
run:
  seed: 1
  duration: 600
  start_position: [9.2, 8.47, 1.2]  # the centre of the south-west chamber (junction 0)
  start_yaw_deg: 0

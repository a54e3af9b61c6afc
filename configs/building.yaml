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
lattice:
  limits:
    # A vehicle that yaws twice as fast as the office's (1 rad/s) within a yaw-acceleration
    # bound that the controller tracks (the yaw torque costs thrust; without the bound, yaw
    # reversals at ~7 rad/s^2 put it 0.14 m off its reference). 60 runs (3 strategies, seeds
    # 1-20, 600 s, seeded take-offs): median surface coverage 0.901-0.910 (0.897-0.901 at
    # 1 rad/s), no crash, max tracking error 0.014 m, min clearance 0.094 m (results/README,
    # building).
    max_yaw_rate: 2.0   # rad/s
    max_yaw_acc: 4.0    # rad/s^2
sensors:
  thermal:
    # Tilted 15 deg down (the ToF camera stays level; the paper's level mount is the default):
    # a level thermal camera (+-17 deg vertically, 2.5 m of range) sees a person lying on the
    # floor from the flight band only beyond its range.
    rpy: [-1.83, 0.0, -1.57]
global:
  # Person inspection (README, Beyond one room): a glimpsed person seen from fewer than 6 of
  # 8 bearings is flown round. With the tilt, 3 strategies x seeds 1-30 x 600 s: people found
  # CMI+MI 26 -> 78 of 150 (median per run 1 -> 3), MI 31 -> 74, MI+MI 2 -> 6; surface
  # coverage 0.921 -> 0.911 (median); no emergency stop, min_clearance >= 0.111 m.
  inspect_sectors: 6
feasibility:
  z_min: 0.33   # Sect. IV-A: motion constrained to 0.33 - 3.0 m ...
  z_max: 2.2    # ... but the ceiling is at 2.8 m: keep the vehicle 0.6 m below it
run:
  seed: 1
  duration: 600
  start_position: [10.0, 6.0, 1.2]  # corridor centre line, 0.9 m from both corridor walls
  start_yaw_deg: 0                  # facing east along the corridor

# A real scanned office (Replica office_0, ../shared/scenes in this workplace; Replica
# Research Terms, not bundled) turned into a thermal scene: its RGB colours are ignored,
# the room is at ambient temperature, and people and a radiator are added.
#   mmexplore run -c configs/replica_office0.yaml --set scene.mesh=/path/to/replica_office0.ply
scene:
  mesh: ../../shared/scenes/replica_office0.ply
  transform:
    translation: [0, 0, 1.17]   # the scan's floor is at z = -1.17: put it at 0
  temperature:
    use_colour: false            # RGB, not temperature
    ambient: 21
  heat_sources:
    - name: victim
      kind: person
      shape: person_lying
      mode: insert
      position: [0.0, -2.65, 0.0]
      yaw_deg: 90
      temperature: 35
      clothed_temperature: 30
    - name: standing_person
      kind: person
      shape: person_standing
      mode: insert
      position: [1.5, 0.3, 0.0]
      yaw_deg: 180
      temperature: 36
      clothed_temperature: 31
    - name: radiator
      kind: radiator
      shape: box
      mode: paint
      position: [2.25, -1.5, 0.6]   # on the east wall of the scan
      size: [0.4, 1.0, 0.5]
      temperature: 50
      falloff: 0.1
feasibility:
  safety_margin: 0.05        # keeps the vehicle off surfaces it is already next to (0: crashes seen)
  unknown_is_blocked: true       # fly through observed free space only
run:
  start_position: [0.5, -0.5, 1.2]

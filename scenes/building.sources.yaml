# People and heat sources of the scene (scene.heat_sources_file)
- name: radiator_office  # unique name, used in the metrics
  kind: radiator  # person, radiator, screen, ... (free text)
  shape: box  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [3, 0.19, 0.45]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 0  # heading about +z (deg)
  size: [1.2, 0.08, 0.6]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 52  # surface or skin temperature (degC)
  clothed_temperature: 52  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: radiator_lab  # unique name, used in the metrics
  kind: radiator  # person, radiator, screen, ... (free text)
  shape: box  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [7.5, 11.81, 0.45]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 0  # heading about +z (deg)
  size: [1.2, 0.08, 0.6]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 52  # surface or skin temperature (degC)
  clothed_temperature: 52  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: server_racks  # unique name, used in the metrics
  kind: machine  # person, radiator, screen, ... (free text)
  shape: box  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [14.4, 9.9, 1]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 0  # heading about +z (deg)
  size: [0.6, 1.8, 2]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 40  # surface or skin temperature (degC)
  clothed_temperature: 40  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: seated_person_office  # unique name, used in the metrics
  kind: person  # person, radiator, screen, ... (free text)
  shape: person_sitting  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [1.6, 1.74, 0]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: -90  # heading about +z (deg)
  size: [0.5, 0.5, 0.5]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 36  # surface or skin temperature (degC)
  clothed_temperature: 31  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: standing_person_meeting  # unique name, used in the metrics
  kind: person  # person, radiator, screen, ... (free text)
  shape: person_standing  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [12.3, 1, 0]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 150  # heading about +z (deg)
  size: [0.5, 0.5, 0.5]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 36  # surface or skin temperature (degC)
  clothed_temperature: 31  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: lying_person_lounge  # unique name, used in the metrics
  kind: person  # person, radiator, screen, ... (free text)
  shape: person_lying  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [18.6, 1.7, 0]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 90  # heading about +z (deg)
  size: [0.5, 0.5, 0.5]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 35  # surface or skin temperature (degC)
  clothed_temperature: 30  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: standing_person_storage  # unique name, used in the metrics
  kind: person  # person, radiator, screen, ... (free text)
  shape: person_standing  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [1.2, 11, 0]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: -90  # heading about +z (deg)
  size: [0.5, 0.5, 0.5]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 36  # surface or skin temperature (degC)
  clothed_temperature: 31  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: lying_person_rest_room  # unique name, used in the metrics
  kind: person  # person, radiator, screen, ... (free text)
  shape: person_lying  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [17.9, 10.7, 0.5]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 0  # heading about +z (deg)
  size: [0.5, 0.5, 0.5]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 35  # surface or skin temperature (degC)
  clothed_temperature: 30  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)

# People and heat sources of the scene (scene.heat_sources_file)
- name: seated_person  # unique name, used in the metrics
  kind: person  # person, radiator, screen, ... (free text)
  shape: person_sitting  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [1.6, 1.29, 0]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: -90  # heading about +z (deg)
  size: [0.5, 0.5, 0.5]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 36  # surface or skin temperature (degC)
  clothed_temperature: 31  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: lying_person  # unique name, used in the metrics
  kind: person  # person, radiator, screen, ... (free text)
  shape: person_lying  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [2.6, 2.4, 0]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 25  # heading about +z (deg)
  size: [0.5, 0.5, 0.5]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 35  # surface or skin temperature (degC)
  clothed_temperature: 30  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: radiator  # unique name, used in the metrics
  kind: radiator  # person, radiator, screen, ... (free text)
  shape: box  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [2.6, 4.94, 0.45]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 0  # heading about +z (deg)
  size: [1.2, 0.08, 0.6]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 52  # surface or skin temperature (degC)
  clothed_temperature: 52  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: screen_1  # unique name, used in the metrics
  kind: screen  # person, radiator, screen, ... (free text)
  shape: box  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [1.6, 0.35, 1.03]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: -90  # heading about +z (deg)
  size: [0.04, 0.56, 0.34]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 34  # surface or skin temperature (degC)
  clothed_temperature: 34  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)
- name: screen_2  # unique name, used in the metrics
  kind: screen  # person, radiator, screen, ... (free text)
  shape: box  # shape of the source
  mode: label  # insert new geometry, paint the mesh inside the volume, or only label it
  position: [4.2, 4.25, 1.03]  # world position [x, y, z] (m); people: feet/seat on floor
  yaw_deg: 90  # heading about +z (deg)
  size: [0.04, 0.56, 0.34]  # box edges [x, y, z] (m); sphere/cylinder: [diameter, -, height]
  temperature: 34  # surface or skin temperature (degC)
  clothed_temperature: 34  # people: clothing temperature (degC)
  falloff: 0.03  # paint: blend width outside the volume (m)

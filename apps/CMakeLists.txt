# Thin executables: argument parsing and a call into the library, nothing else.
add_executable(mmexplore mmexplore.cpp)
target_link_libraries(mmexplore PRIVATE mmx mmx_options CLI11::CLI11)

add_executable(make_scene make_scene.cpp)
target_link_libraries(make_scene PRIVATE mmx mmx_options CLI11::CLI11)

# The cave (configs/cave.yaml) is generated, not committed (25 MB): written beside the
# committed scenes whenever make_scene changes. Deterministic: the test
# Cave.DefaultCaveBytesArePinned pins its bytes.
add_custom_command(
  OUTPUT ${CMAKE_SOURCE_DIR}/scenes/cave.ply ${CMAKE_SOURCE_DIR}/scenes/cave.sources.yaml
  COMMAND make_scene --scene cave -o ${CMAKE_SOURCE_DIR}/scenes/cave.ply
  DEPENDS make_scene
  COMMENT "Generating scenes/cave.ply"
  VERBATIM)
add_custom_target(cave_scene ALL
  DEPENDS ${CMAKE_SOURCE_DIR}/scenes/cave.ply ${CMAKE_SOURCE_DIR}/scenes/cave.sources.yaml)

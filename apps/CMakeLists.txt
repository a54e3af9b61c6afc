# Thin executables: argument parsing and a call into the library, nothing else.
add_executable(mmexplore mmexplore.cpp)
target_link_libraries(mmexplore PRIVATE mmx mmx_options CLI11::CLI11)

add_executable(make_scene make_scene.cpp)
target_link_libraries(make_scene PRIVATE mmx mmx_options CLI11::CLI11)

find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per module folder (tests/<module>/*.cpp), mirroring src/.
set(MMX_TEST_MODULES common scene sensors map info planning dynamics experiment)
foreach(module ${MMX_TEST_MODULES})
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(test_sources)
    add_executable(test_${module} ${test_sources})
    target_link_libraries(test_${module} PRIVATE mmx mmx_options GTest::gtest GTest::gtest_main)
    target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # common/
    if(module STREQUAL "scene")
      target_link_libraries(test_scene PRIVATE assimp::assimp)  # exporters make glTF/COLLADA inputs
    endif()
    if(module STREQUAL "map" OR module STREQUAL "experiment")
      target_link_libraries(test_${module} PRIVATE octomap)  # reads map.bt back
    endif()
    target_compile_definitions(test_${module} PRIVATE
      MMX_SOURCE_DIR="${CMAKE_SOURCE_DIR}" MMX_BINARY_DIR="${CMAKE_BINARY_DIR}")
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 120
      PROPERTIES ENVIRONMENT "MMX_BIN=$<TARGET_FILE_DIR:mmexplore>")
  endif()
endforeach()

# Benchmarks: one program per tests/bench/*.cpp.
if(MMX_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${bench_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE mmx mmx_options benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE MMX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
  # OctoMap: the reference the map is measured against (found by the top-level CMakeLists).
  if(TARGET bench_map)
    target_link_libraries(bench_map PRIVATE octomap)
    target_compile_definitions(bench_map PRIVATE MMX_HAVE_OCTOMAP=1)
  endif()
endif()

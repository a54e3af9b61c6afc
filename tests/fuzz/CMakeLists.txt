# libFuzzer targets (clang only): MMX_FUZZ=ON instruments the library for coverage and
# builds one program per target; scripts/fuzz.sh runs them on tests/fuzz/corpus/<target>/.
foreach(target fuzz_config fuzz_mesh)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mmx mmx_options)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

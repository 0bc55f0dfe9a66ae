# libFuzzer targets: tests/fuzz/fuzz_<name>.cpp -> fuzz_<name>. Seed corpora in
# tests/fuzz/corpus/<name>/. Run by scripts/fuzz.sh (part of the test command).
file(GLOB fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS fuzzers)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE tihdp_analysis_trace)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

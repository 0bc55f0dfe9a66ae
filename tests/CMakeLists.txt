find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)

# One test executable per source folder: tests/<folder>/*_test.cpp -> <folder>_tests.
foreach(folder model sim policy analysis reports apps)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(srcs)
    add_executable(${folder}_tests ${srcs})
    target_link_libraries(${folder}_tests PRIVATE tihdp_${folder} GTest::gtest_main GTest::gmock
                          rapidcheck rapidcheck_gtest)
    target_include_directories(${folder}_tests PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${folder}_tests PRIVATE
        TIHDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TIHDP_TESTDATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
    if(folder STREQUAL "analysis")
      target_link_libraries(${folder}_tests PRIVATE tihdp_properties nlohmann_json::nlohmann_json)
    endif()
    if(folder STREQUAL "reports")
      target_link_libraries(${folder}_tests PRIVATE nlohmann_json::nlohmann_json)
    endif()
    if(folder STREQUAL "apps")
      target_compile_definitions(${folder}_tests PRIVATE TIHDP_BINARY="$<TARGET_FILE:tihdp>")
      add_dependencies(${folder}_tests tihdp)
    endif()
    gtest_discover_tests(${folder}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
  endif()
endforeach()

# 8 vs 16 lanes: the lane-comparison run built against the simulator with the other block
# width (sim/CMakeLists.txt), run by tests/sim/lanes_test.cpp.
if(TARGET tihdp_sim_other_lanes AND TARGET sim_tests)
  add_executable(sim_other_lanes sim/other_lanes_main.cpp)
  target_link_libraries(sim_other_lanes PRIVATE tihdp_sim_other_lanes)
  target_include_directories(sim_other_lanes PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(sim_tests PRIVATE TIHDP_OTHER_LANES_TOOL="$<TARGET_FILE:sim_other_lanes>")
  add_dependencies(sim_tests sim_other_lanes)
endif()

if(TIHDP_FUZZ)
  add_subdirectory(fuzz)
endif()
if(TIHDP_BENCHMARKS AND NOT TIHDP_SANITIZE AND NOT TIHDP_FUZZ)
  add_subdirectory(bench)
endif()

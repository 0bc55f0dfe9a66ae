find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)

# One test executable per source folder, subfolders included:
#   tests/<folder>/*_test.cpp -> <folder>_tests, linked with tihdp_<folder>
# where <folder> is the path with '/' replaced by '_' (tests/analysis/run -> analysis_run_tests,
# linked with tihdp_analysis_run). A new room with a library of that name needs no edit here.
file(GLOB_RECURSE all_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(test_dirs "")
foreach(src IN LISTS all_tests)
  get_filename_component(dir ${src} DIRECTORY)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${dir})
  list(APPEND test_dirs ${rel})
endforeach()
list(REMOVE_DUPLICATES test_dirs)

foreach(rel IN LISTS test_dirs)
  string(REPLACE "/" "_" name ${rel})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${rel}/*_test.cpp)
  add_executable(${name}_tests ${srcs})
  target_link_libraries(${name}_tests PRIVATE tihdp_${name} GTest::gtest_main GTest::gmock
                        rapidcheck rapidcheck_gtest nlohmann_json::nlohmann_json)
  target_include_directories(${name}_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name}_tests PRIVATE
      TIHDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TIHDP_TESTDATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  if(TARGET tihdp_learned)
    add_dependencies(${name}_tests tihdp_learned)  # loaded at run time (policy/learned/backend.h)
  endif()
  if(name STREQUAL "policy_learned_torch_backend")
    # The networks are tested directly: the test links the torch backend library (its nets::
    # symbols), the torch-free half it was built against, and torch's headers and libraries.
    target_link_libraries(${name}_tests PRIVATE tihdp_policy ${TORCH_LIBRARIES})
  endif()
  if(name STREQUAL "apps")
    target_compile_definitions(${name}_tests PRIVATE TIHDP_BINARY="$<TARGET_FILE:tihdp>")
    add_dependencies(${name}_tests tihdp)
    if(TARGET tihdp_learned)
      # Writes policy files with a NaN or infinite weight (tests/apps/tools/poison_policy.cpp).
      add_executable(poison_policy apps/tools/poison_policy.cpp)
      target_link_libraries(poison_policy PRIVATE tihdp_learned tihdp_policy ${TORCH_LIBRARIES})
      target_include_directories(poison_policy PRIVATE ${PROJECT_SOURCE_DIR})
      target_compile_definitions(${name}_tests PRIVATE
          TIHDP_POISON_POLICY="$<TARGET_FILE:poison_policy>")
      add_dependencies(${name}_tests poison_policy)
    endif()
  endif()
  gtest_discover_tests(${name}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endforeach()

# The README's figures table against a fresh default `tihdp eval` (scripts/readme_figures.sh).
# Registered in the sanitizer build too: the default eval (128 episodes x 3 teams x
# 4 scenarios) takes 1.5 s in the release build and 11.6 s under ASan + UBSan
# (RelWithDebInfo), measured on 2 shared cores, with the same figures in both. Not in fuzz
# builds (they build only the fuzz targets).
if(NOT TIHDP_FUZZ)
  add_executable(readme_figures readme/readme_figures.cpp)
  target_link_libraries(readme_figures PRIVATE nlohmann_json::nlohmann_json)
  add_test(NAME readme_figures_tool
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme/readme_figures_test.sh
                   $<TARGET_FILE:readme_figures>)
  add_test(NAME readme_figures_current
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/readme_figures.sh --check)
  set_tests_properties(readme_figures_current PROPERTIES
      ENVIRONMENT "TIHDP=$<TARGET_FILE:tihdp>;README_FIGURES=$<TARGET_FILE:readme_figures>"
      TIMEOUT 300 LABELS readme)
  set_tests_properties(readme_figures_tool PROPERTIES LABELS readme)
endif()

# The HTML report in a real browser (Debian's headless Chromium, puppeteer-core; installed by
# scripts/setup_web.sh): `tihdp report` on a small run, then the page test on its report.html and
# on the fixtures. Not under the sanitizers (one browser run of the release build is the test).
if(NOT TIHDP_FUZZ AND NOT TIHDP_SANITIZE)
  add_test(NAME browser_report
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_e2e.sh $<TARGET_FILE:tihdp>
                   ${CMAKE_CURRENT_BINARY_DIR}/browser_report)
  set_tests_properties(browser_report PROPERTIES TIMEOUT 300 LABELS browser)
endif()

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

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

if(TIHDP_FUZZ)
  add_subdirectory(fuzz)
endif()
if(TIHDP_BENCHMARKS AND NOT TIHDP_SANITIZE AND NOT TIHDP_FUZZ)
  add_subdirectory(bench)
endif()

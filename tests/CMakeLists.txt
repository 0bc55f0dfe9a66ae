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
  if(name STREQUAL "apps")
    target_compile_definitions(${name}_tests PRIVATE TIHDP_BINARY="$<TARGET_FILE:tihdp>")
    add_dependencies(${name}_tests tihdp)
  endif()
  gtest_discover_tests(${name}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endforeach()

if(TIHDP_FUZZ)
  add_subdirectory(fuzz)
endif()
if(TIHDP_BENCHMARKS AND NOT TIHDP_SANITIZE AND NOT TIHDP_FUZZ)
  add_subdirectory(bench)
endif()

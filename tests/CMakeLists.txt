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
    gtest_discover_tests(${folder}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
  endif()
endforeach()

if(TIHDP_FUZZ)
  add_subdirectory(fuzz)
endif()
if(TIHDP_BENCHMARKS AND NOT TIHDP_SANITIZE AND NOT TIHDP_FUZZ)
  add_subdirectory(bench)
endif()

# The `tihdp` command-line program: a thin layer over the libraries.
file(GLOB TIHDP_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TIHDP_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/props_main.cpp)
add_library(tihdp_apps ${TIHDP_APP_SOURCES})
target_include_directories(tihdp_apps PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_apps PUBLIC tihdp_reports CLI11::CLI11)
add_executable(tihdp main.cpp)
target_link_libraries(tihdp PRIVATE tihdp_apps)
if(TARGET tihdp_learned)  # not in fuzz builds
  add_dependencies(tihdp tihdp_learned)  # loaded at run time by learned teams and `train`
endif()

# tihdp-props: the priority-layer property suite for users (Catch2 runner: tags pick checks,
# reporters give console/JUnit/XML output), built on RapidCheck's Catch2 integration.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/props_main.cpp)
  find_package(Catch2 REQUIRED)
  add_executable(tihdp-props props_main.cpp)
  target_link_libraries(tihdp-props PRIVATE tihdp_properties Catch2::Catch2)
endif()

# The `tihdp` command-line program: a thin layer over the libraries.
file(GLOB TIHDP_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TIHDP_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(tihdp_apps ${TIHDP_APP_SOURCES})
target_include_directories(tihdp_apps PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_apps PUBLIC tihdp_reports CLI11::CLI11)
add_executable(tihdp main.cpp)
target_link_libraries(tihdp PRIVATE tihdp_apps)

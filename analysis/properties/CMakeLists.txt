find_package(rapidcheck REQUIRED)
file(GLOB TIHDP_PROPERTIES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tihdp_properties ${TIHDP_PROPERTIES_SOURCES})
target_include_directories(tihdp_properties PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_properties PUBLIC tihdp_policy rapidcheck)
# The room's name, as the other rooms are named (tests link tihdp_analysis_<room>).
add_library(tihdp_analysis_properties ALIAS tihdp_properties)

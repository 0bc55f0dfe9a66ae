file(GLOB TIHDP_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tihdp_analysis ${TIHDP_ANALYSIS_SOURCES})
target_include_directories(tihdp_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_analysis PUBLIC tihdp_policy)

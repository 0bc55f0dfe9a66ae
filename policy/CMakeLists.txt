file(GLOB TIHDP_POLICY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tihdp_policy ${TIHDP_POLICY_SOURCES})
target_include_directories(tihdp_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_policy PUBLIC tihdp_sim)

file(GLOB TIHDP_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tihdp_analysis ${TIHDP_ANALYSIS_SOURCES})
target_include_directories(tihdp_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_analysis PUBLIC tihdp_policy)
# Z3 ships no CMake config on Debian 12: link it by name (proofs only, kept private).
target_link_libraries(tihdp_analysis PRIVATE z3 nlohmann_json::nlohmann_json)

# RapidCheck generators and properties of the priority layer, shared by the GoogleTest suite
# and the user-facing Catch2 runner `tihdp-props`.
add_subdirectory(properties)

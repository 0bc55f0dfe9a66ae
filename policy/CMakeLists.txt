# Scripted teams, the priority layer, and the learned policies with their MAPPO trainer
# (policy/learned/). Only the few translation units under policy/learned/ that implement the
# networks include torch headers; libtorch is a PRIVATE dependency, so no other target sees
# them (one torch TU takes ~22 s and 1.3 GB to compile).
file(GLOB TIHDP_POLICY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/learned/*.cpp)
add_library(tihdp_policy ${TIHDP_POLICY_SOURCES})
target_include_directories(tihdp_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_policy PUBLIC tihdp_sim nlohmann_json::nlohmann_json
                      PRIVATE ${TORCH_LIBRARIES})
# tests/policy/learned/*_test.cpp link "tihdp_policy_learned" (tests/CMakeLists.txt naming).
add_library(tihdp_policy_learned ALIAS tihdp_policy)

# analysis/: one room (subfolder, library) per concern. Dependencies only downward:
#   run        (episodes, metrics)            <- policy
#   monitors   (runtime monitors, feeding)    <- run (its public RunEpisodes, for live checks)
#   proofs     (Z3 proofs of the priority layer) <- policy
#   properties (RapidCheck property suite)    <- policy
# Rooms to come (optimality, collisions, specifications/falsification) join the same way.
function(tihdp_analysis_room name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(tihdp_analysis_${name} ${srcs})
  target_include_directories(tihdp_analysis_${name} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

tihdp_analysis_room(run)
target_link_libraries(tihdp_analysis_run PUBLIC tihdp_policy)

tihdp_analysis_room(monitors)
target_link_libraries(tihdp_analysis_monitors PUBLIC tihdp_analysis_run)

tihdp_analysis_room(proofs)
# Z3 ships no CMake config on Debian 12: link it by name (kept private to the room).
target_link_libraries(tihdp_analysis_proofs PUBLIC tihdp_policy PRIVATE z3)

# RapidCheck generators and properties of the priority layer, shared by the GoogleTest suite
# and the user-facing Catch2 runner `tihdp-props`.
add_subdirectory(properties)

# Everything above, for the layers that use all of analysis (reports, apps).
add_library(tihdp_analysis INTERFACE)
target_link_libraries(tihdp_analysis INTERFACE tihdp_analysis_run tihdp_analysis_monitors
                      tihdp_analysis_proofs)

# analysis/: one room (subfolder, library) per concern. Dependencies only downward:
#   trace      (trace records, the observer interface, file formats, feeding from files) <- policy
#   run        (episodes, metrics, the one driver of observers: fresh run or file) <- trace
#   monitors   (runtime monitors: observers)  <- run
#   proofs     (Z3 proofs of the priority layer) <- policy
#   properties (RapidCheck property suite)    <- policy
#   optimality (assignment, coalition ILP, time-extended plan, team sizes, oracle, gap) <- run
#   collisions (FCL collision audit of rollouts) <- run
#   specifications (STL safety specifications, robustness per episode) <- run
#   falsification (search for violating starts) <- specifications
#   gates      (the deployment gates and the verdict) <- monitors, proofs, collisions, falsification
function(tihdp_analysis_room name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(tihdp_analysis_${name} ${srcs})
  target_include_directories(tihdp_analysis_${name} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

tihdp_analysis_room(trace)
target_link_libraries(tihdp_analysis_trace PUBLIC tihdp_policy PRIVATE nlohmann_json::nlohmann_json)

tihdp_analysis_room(run)
target_link_libraries(tihdp_analysis_run PUBLIC tihdp_analysis_trace)

tihdp_analysis_room(monitors)
target_link_libraries(tihdp_analysis_monitors PUBLIC tihdp_analysis_run)

tihdp_analysis_room(proofs)
# Z3 ships no CMake config on Debian 12: link it by name (kept private to the room).
target_link_libraries(tihdp_analysis_proofs PUBLIC tihdp_policy PRIVATE z3)

# COIN-OR Cbc (coalition ILP) and Ipopt (team sizes from contact mechanics), private to the
# room; Ipopt's pkg-config flags carry -DHAVE_CSTDDEF, which its headers need.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
tihdp_analysis_room(optimality)
target_link_libraries(tihdp_analysis_optimality PUBLIC tihdp_analysis_run Eigen3::Eigen
                      PRIVATE PkgConfig::CBC PkgConfig::IPOPT)

# FCL 0.7 (Debian libfcl-dev), private to the room: its headers stay out of the public one.
find_package(fcl REQUIRED)
tihdp_analysis_room(collisions)
# FCL internals under detail/ (the room's glob takes only the top folder).
file(GLOB collisions_detail CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/collisions/detail/*.cpp)
target_sources(tihdp_analysis_collisions PRIVATE ${collisions_detail})
target_link_libraries(tihdp_analysis_collisions PUBLIC tihdp_analysis_run PRIVATE fcl)

# Signal temporal logic specifications over rollouts; yaml-cpp (spec files) private to the room.
# The shipped default_specs.yaml (safety) and performance_specs.yaml are compiled in
# (LoadSpecifications("default" / "performance")): read at configure time, re-read when they
# change.
tihdp_analysis_room(specifications)
set(tihdp_default_specs ${CMAKE_CURRENT_SOURCE_DIR}/specifications/default_specs.yaml)
set(tihdp_performance_specs ${CMAKE_CURRENT_SOURCE_DIR}/specifications/performance_specs.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${tihdp_default_specs}
             ${tihdp_performance_specs})
file(READ ${tihdp_default_specs} tihdp_default_specs_text)
file(READ ${tihdp_performance_specs} tihdp_performance_specs_text)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/specifications_default.cpp CONTENT
  "// Generated from analysis/specifications/{default,performance}_specs.yaml by analysis/CMakeLists.txt.
#include \"analysis/specifications/spec_file.h\"
namespace analysis::specifications {
std::string_view DefaultSpecificationsYaml() {
  return R\"tihdp_yaml(@tihdp_default_specs_text@)tihdp_yaml\";
}
std::string_view PerformanceSpecificationsYaml() {
  return R\"tihdp_yaml(@tihdp_performance_specs_text@)tihdp_yaml\";
}
}  // namespace analysis::specifications
" @ONLY)
target_sources(tihdp_analysis_specifications PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/specifications_default.cpp)
target_link_libraries(tihdp_analysis_specifications PUBLIC tihdp_analysis_run PRIVATE yaml-cpp)

# RapidCheck generators and properties of the priority layer, shared by the GoogleTest suite
# and the user-facing Catch2 runner `tihdp-props`.
find_package(NLopt REQUIRED)
tihdp_analysis_room(falsification)
target_link_libraries(tihdp_analysis_falsification PUBLIC tihdp_analysis_specifications
                      PRIVATE NLopt::nlopt)

# The deployment gates and the verdict over the rooms above (the report and the audits judge
# with them).
tihdp_analysis_room(gates)
target_link_libraries(tihdp_analysis_gates PUBLIC tihdp_analysis_monitors tihdp_analysis_proofs
                      tihdp_analysis_collisions tihdp_analysis_falsification)

add_subdirectory(properties)

# Everything above, for the layers that use all of analysis (reports, apps).
add_library(tihdp_analysis INTERFACE)
target_link_libraries(tihdp_analysis INTERFACE tihdp_analysis_trace tihdp_analysis_run
                      tihdp_analysis_monitors
                      tihdp_analysis_proofs tihdp_analysis_optimality
                      tihdp_analysis_collisions tihdp_analysis_specifications
                      tihdp_analysis_falsification tihdp_analysis_gates)

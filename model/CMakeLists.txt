# Embed the shipped scenarios into the library (see builtin_scenarios.h).
file(GLOB TIHDP_SCENARIO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.yaml)
list(SORT TIHDP_SCENARIO_FILES)
set(TIHDP_EMBED_CPP ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios_data.cpp)
string(REPLACE ";" "|" TIHDP_SCENARIO_ARG "${TIHDP_SCENARIO_FILES}")
add_custom_command(
  OUTPUT ${TIHDP_EMBED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${TIHDP_EMBED_CPP} "-DFILES=${TIHDP_SCENARIO_ARG}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_scenarios.cmake
  DEPENDS ${TIHDP_SCENARIO_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_scenarios.cmake
  COMMENT "Embedding shipped scenarios"
  VERBATIM)

file(GLOB TIHDP_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tihdp_model ${TIHDP_MODEL_SOURCES} ${TIHDP_EMBED_CPP})
target_include_directories(tihdp_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_model PRIVATE yaml-cpp)

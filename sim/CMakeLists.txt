file(GLOB TIHDP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cpp)
add_library(tihdp_sim ${TIHDP_SIM_SOURCES})
target_include_directories(tihdp_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_sim PUBLIC tihdp_model Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
# The hot loops are written per lane and rely on the auto-vectorizer.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/detail/solver.cpp PROPERTIES COMPILE_OPTIONS "-O3")

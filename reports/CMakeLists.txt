# reports/: every formatter (Table III, the check report, the proof report) and the one set of
# text, escaping and atomic-output helpers (output.h).
file(GLOB TIHDP_REPORTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tihdp_reports ${TIHDP_REPORTS_SOURCES})
target_include_directories(tihdp_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_reports PUBLIC tihdp_analysis PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(tihdp_reports PRIVATE TIHDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

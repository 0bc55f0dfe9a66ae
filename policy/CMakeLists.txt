# Scripted teams, the priority layer and the torch-free half of the learned policies
# (observations, the layers' glue, GAE, value normalization, configs, policy-file descriptions)
# in tihdp_policy; the networks, the MAPPO trainer and the learned team in the shared library
# tihdp_learned (policy/learned/torch_backend/), the only target that links libtorch. It is
# loaded with dlopen on first use (policy/learned/backend.h): loading libtorch costs ~1.1 s
# per process, which every test and every `tihdp` call paid while it was linked in.
file(GLOB TIHDP_POLICY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/learned/*.cpp)
add_library(tihdp_policy ${TIHDP_POLICY_SOURCES})
target_include_directories(tihdp_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_policy PUBLIC tihdp_sim nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# tests/policy/learned/*_test.cpp link "tihdp_policy_learned" (tests/CMakeLists.txt naming).
add_library(tihdp_policy_learned ALIAS tihdp_policy)

if(NOT TIHDP_FUZZ)
  file(GLOB TIHDP_LEARNED_SOURCES CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/learned/torch_backend/*.cpp)
  add_library(tihdp_learned SHARED ${TIHDP_LEARNED_SOURCES})
  target_link_libraries(tihdp_learned PRIVATE tihdp_policy ${TORCH_LIBRARIES})
  # The static libraries inside it are built position-independent (top-level CMakeLists.txt).
  target_compile_definitions(tihdp_policy PRIVATE
      TIHDP_LEARNED_BACKEND="$<TARGET_FILE:tihdp_learned>")
  # tests/policy/learned/torch_backend/*_test.cpp test the networks directly.
  add_library(tihdp_policy_learned_torch_backend ALIAS tihdp_learned)
endif()

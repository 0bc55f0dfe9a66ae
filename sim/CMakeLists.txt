file(GLOB TIHDP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/detail/*.cpp)
list(REMOVE_ITEM TIHDP_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cpu_check.cpp)
add_library(tihdp_sim ${TIHDP_SIM_SOURCES})
target_include_directories(tihdp_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tihdp_sim PUBLIC tihdp_model Threads::Threads)
# kLanes (sim/batch_state.h) must be the same in every translation unit that sees it.
target_compile_definitions(tihdp_sim PUBLIC TIHDP_LANES=${TIHDP_LANES})
# The hot loops are written per lane and rely on the auto-vectorizer.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/detail/solver.cpp PROPERTIES COMPILE_OPTIONS "-O3")

# A 16-lane build needs AVX-512: check for it before main() in code built for plain x86-64,
# so a CPU without it gets a message instead of SIGILL. --undefined pulls the check's object
# out of the static library into every program that links the simulator.
function(tihdp_sim_cpu_check target lanes)
  if(lanes EQUAL 16 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_sources(${target} PRIVATE ${PROJECT_SOURCE_DIR}/sim/cpu_check.cpp)
    target_link_options(${target} INTERFACE "LINKER:--undefined=tihdp_require_avx512")
  endif()
endfunction()
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cpu_check.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64")
tihdp_sim_cpu_check(tihdp_sim ${TIHDP_LANES})

# The simulator core built a second time with the other block width (8 <-> 16 lanes), for the
# test that both widths give the same bits (tests/sim/lanes_test.cpp, tool sim_other_lanes).
# Built only when the compiler can target AVX-512; whether the CPU can run it is checked when
# the test runs.
if(TIHDP_TESTS AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=x86-64-v4" TIHDP_HAVE_MARCH_V4)
  if(TIHDP_HAVE_MARCH_V4)
    if(TIHDP_LANES EQUAL 8)
      set(TIHDP_OTHER_LANES 16)
      set(other_march "x86-64-v4")
    else()
      set(TIHDP_OTHER_LANES 8)
      set(other_march "x86-64-v3")
    endif()
    set(TIHDP_OTHER_LANES ${TIHDP_OTHER_LANES} PARENT_SCOPE)
    set(core actions.cpp batch_state.cpp layout.cpp step.cpp thread_pool.cpp detail/solver.cpp)
    list(TRANSFORM core PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
    add_library(tihdp_sim_other_lanes STATIC EXCLUDE_FROM_ALL ${core})
    target_include_directories(tihdp_sim_other_lanes PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(tihdp_sim_other_lanes PUBLIC tihdp_model Threads::Threads)
    target_compile_definitions(tihdp_sim_other_lanes PUBLIC TIHDP_LANES=${TIHDP_OTHER_LANES})
    # After the global -march, so it wins.
    target_compile_options(tihdp_sim_other_lanes PUBLIC -march=${other_march})
    tihdp_sim_cpu_check(tihdp_sim_other_lanes ${TIHDP_OTHER_LANES})
  endif()
endif()

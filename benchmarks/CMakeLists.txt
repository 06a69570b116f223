# Benchmarks: built with the project, never run by ctest (STYLE P2). Results go to
# benchmarks/results/<machine>/*.csv via scripts/bench.sh.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE DYN_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.c)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)
  target_link_libraries(${name} PRIVATE dynsim m)
  target_compile_definitions(${name} PRIVATE DYN_COMMIT="${DYN_GIT_COMMIT}"
                             DYN_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
endforeach()

# issue 12's MuJoCo side-by-side (benchmarks/README.md): only when libmujoco-dev is installed;
# never part of ctest.
find_path(DYN_MUJOCO_INCLUDE mujoco/mujoco.h)
find_library(DYN_MUJOCO_LIB mujoco)
if(DYN_MUJOCO_INCLUDE AND DYN_MUJOCO_LIB)
  add_executable(mujoco_kick ${CMAKE_CURRENT_SOURCE_DIR}/mujoco_kick.c)
  set_target_properties(mujoco_kick PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)
  target_include_directories(mujoco_kick PRIVATE ${DYN_MUJOCO_INCLUDE})
  target_link_libraries(mujoco_kick PRIVATE dynsim ${DYN_MUJOCO_LIB} m)
  target_compile_definitions(mujoco_kick PRIVATE DYN_COMMIT="${DYN_GIT_COMMIT}")
  message(STATUS "MuJoCo found (${DYN_MUJOCO_LIB}): building benchmarks/mujoco_kick")
else()
  message(STATUS "MuJoCo not found: benchmarks/mujoco_kick is not built")
endif()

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

# Every tests/<group>/*_test.c is one test program, run by ctest from the source tree root so
# that tests can open models/ and data/ by relative path. Tests that need Simbody link the
# whole library; pure-C tests (io, muscle) could link dynsim_core alone but linking dynsim
# keeps one rule.
set(DYN_TEST_GROUPS unit io analytic regression)
foreach(group ${DYN_TEST_GROUPS})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*_test.c
                                     ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${group}_${name} ${src})
    set_target_properties(${group}_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    target_include_directories(${group}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/c_api)
    target_link_libraries(${group}_${name} PRIVATE dynsim dynsim_core Threads::Threads m)
    if(src MATCHES "\\.cpp$")
      # white-box shim tests (the FunctionBased oracle) see the shim internals and Simbody
      target_include_directories(${group}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/c_api/shim)
      target_link_libraries(${group}_${name} PRIVATE SimTKsimbody)
    endif()
    add_test(NAME ${group}/${name} COMMAND ${group}_${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(${group}/${name} PROPERTIES ENVIRONMENT "DYN_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 600)
  endforeach()
endforeach()

# the held-out excitation-search test is long (10 searches): label it slow; the sanitizer run
# leaves it out (scripts/test.sh --sanitize, DYN_SANITIZE_EXCLUDE)
if(TEST regression/optimize_heldout_test)
  set_tests_properties(regression/optimize_heldout_test PROPERTIES LABELS slow TIMEOUT 1500)
endif()

# CLI tests: tests/cli/*.sh run the built binary (exit codes, stderr, outputs).
file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(src ${cli_tests})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME cli/${name} COMMAND bash ${src} $<TARGET_FILE:dynsim_cli> WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli/${name} PROPERTIES ENVIRONMENT "DYN_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 600)
endforeach()

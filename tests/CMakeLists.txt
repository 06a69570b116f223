# Every tests/<group>/*_test.c is one test program, run by ctest from the source tree root so
# that tests can open models/ and data/ by relative path. A test that uses only the public
# headers links the shared libdynsim, as users do (so a function missing from the .so fails to
# link). A white-box test that includes src/ internals ("io/...", "muscle/...", "tools/...", ...)
# or the shim's internal.hpp links dynsim_static instead: the same objects as an archive, where
# the hidden (non-DYN_API) internal functions are still visible to the static linker.
set(DYN_TEST_GROUPS unit io analytic regression)
foreach(group ${DYN_TEST_GROUPS})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*_test.c
                                     ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${group}_${name} ${src})
    set_target_properties(${group}_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    target_include_directories(${group}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/c_api)
    file(READ ${src} body)
    if(body MATCHES "#include \"(common|io|muscle|model|tools)/|#include \"internal\\.hpp\"")
      target_link_libraries(${group}_${name} PRIVATE dynsim_static Threads::Threads m)
    else()
      target_link_libraries(${group}_${name} PRIVATE dynsim Threads::Threads m)
    endif()
    if(src MATCHES "\\.cpp$")
      # white-box shim tests (the FunctionBased oracle) see the shim internals and Simbody
      target_include_directories(${group}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/c_api/shim)
      target_link_libraries(${group}_${name} PRIVATE SimTKsimbody)
    endif()
    add_test(NAME ${group}/${name} COMMAND ${group}_${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(${group}/${name} PROPERTIES ENVIRONMENT "DYN_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 600)
  endforeach()
endforeach()

# CLI tests: tests/cli/*.sh run the built binary (exit codes, stderr, outputs). A script whose
# tool is missing (ImageMagick, Xvfb, gnuplot) exits 77 and ctest shows it as skipped.
# the held-out excitation-search test is long (10 searches); the sanitizer run leaves it out
# (scripts/test.sh --sanitize, DYN_SANITIZE_EXCLUDE); labelled slow below
if(TEST regression/optimize_heldout_test)
  set_tests_properties(regression/optimize_heldout_test PROPERTIES TIMEOUT 1500)
endif()
# three full default searches, and one over body40's 88 muscles: long on a shared machine
foreach(t regression/optimize_issue_kicks_test regression/optimize_many_muscles_test)
  if(TEST ${t})
    set_tests_properties(${t} PROPERTIES TIMEOUT 1500)
  endif()
endforeach()

file(GLOB cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(src ${cli_tests})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME cli/${name} COMMAND bash ${src} $<TARGET_FILE:dynsim_cli> WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli/${name} PROPERTIES ENVIRONMENT "DYN_BUILD_DIR=${CMAKE_BINARY_DIR}" TIMEOUT 600
                       SKIP_RETURN_CODE 77)
endforeach()

# Library-boundary tests: tests/install/symbols.sh (exported symbols = c_api/*.h declarations)
# and tests/install/install.sh (cmake --install into a temporary prefix, then the README example
# built against it with pkg-config and with find_package). Exit 77 = a tool is missing: skipped.
add_test(NAME install/symbols COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/symbols.sh
         $<TARGET_FILE:dynsim> WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME install/install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install.sh
         ${CMAKE_BINARY_DIR} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(install/symbols install/install PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
if(DYN_SANITIZE OR DYN_TSAN)
  # an instrumented libdynsim cannot be loaded by the uninstrumented example program (the
  # sanitizer runtime must come first); the normal build runs this test
  set_tests_properties(install/install PROPERTIES DISABLED TRUE)
endif()

# Each public header compiles on its own, as the first include of a C99 and of a C++ file
# (-Wall -Wextra -Wpedantic -Werror): the files are generated over c_api/*.h, and the test
# builds them (the target is not part of the normal build).
file(GLOB dyn_public_headers CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/c_api/*.h)
set(dyn_header_sources)
foreach(h ${dyn_public_headers})
  get_filename_component(hn ${h} NAME_WE)
  foreach(ext c cpp)
    set(f ${CMAKE_CURRENT_BINARY_DIR}/header_check/${hn}_alone.${ext})
    file(CONFIGURE OUTPUT ${f} CONTENT "#include \"${hn}.h\"\nint ${hn}_alone_${ext} = 0;\n")
    list(APPEND dyn_header_sources ${f})
  endforeach()
endforeach()
add_library(dynsim_header_check OBJECT EXCLUDE_FROM_ALL ${dyn_header_sources})
target_include_directories(dynsim_header_check PRIVATE ${CMAKE_SOURCE_DIR}/c_api)
target_compile_options(dynsim_header_check PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_test(NAME unit/headers_alone COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR}
         --target dynsim_header_check)

# Labels: every test is `fast` or `slow` (`ctest -L fast`, `bash scripts/test.sh --fast`).
# slow = more than about 5 s on this 2-core machine, or heavy (compiles, installs, Xvfb).
set(DYN_SLOW_TESTS analytic/forward_test regression/optimize_recovery_test unit/optimize_test
    unit/geometry_test unit/muscle_equilibrium_test cli/view cli/geometry cli/plot cli/animate
    install/install unit/headers_alone regression/optimize_heldout_test
    regression/optimize_nodes_test regression/objective_smooth_test
    regression/optimize_issue_kicks_test regression/optimize_many_muscles_test
    analytic/wrap_dynamics_test)
get_property(dyn_all_tests DIRECTORY PROPERTY TESTS)
foreach(t ${dyn_all_tests})
  if(t IN_LIST DYN_SLOW_TESTS)
    set_tests_properties(${t} PROPERTIES LABELS slow)
  else()
    set_tests_properties(${t} PROPERTIES LABELS fast)
  endif()
endforeach()

# tests/model: the plain-C model layer (src/model) and simulation core (src/sim) alone, linked
# without Simbody (src/sim/ode.c drives CVODE through libdynsim_cvode).
file(GLOB model_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*_test.c)
foreach(src ${model_tests})
  get_filename_component(name ${src} NAME_WE)
  add_executable(model_${name} ${src})
  set_target_properties(model_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_include_directories(model_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/c_api)
  target_link_libraries(model_${name} PRIVATE dynsim_core dynsim_cvode m)
  add_test(NAME model/${name} COMMAND model_${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(model/${name} PROPERTIES LABELS fast)
endforeach()

# tests/cvode: the CVODE driver's own per-step arithmetic (src/sim/cvode/cvode_ops.c) against
# SUNDIALS' routines it stands in for, bit for bit; built from the source with the static
# SUNDIALS libraries, as libdynsim_cvode is (its functions are hidden there).
if(TARGET dynsim_cvode)
  add_executable(cvode_ops_test cvode/cvode_ops_test.c ${CMAKE_SOURCE_DIR}/src/sim/cvode/cvode_ops.c)
  set_target_properties(cvode_ops_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_include_directories(cvode_ops_test PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(cvode_ops_test PRIVATE SUNDIALS::cvode_static SUNDIALS::nvecserial_static
                        SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static m)
  if(TARGET SUNDIALS::sunmatrixsparse_static AND TARGET SUNDIALS::sunlinsolklu_static)
    target_link_libraries(cvode_ops_test PRIVATE SUNDIALS::sunmatrixsparse_static)
    target_compile_definitions(cvode_ops_test PRIVATE DYN_CV_HAVE_KLU)
  endif()
  add_test(NAME cvode/cvode_ops_test COMMAND cvode_ops_test WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(cvode/cvode_ops_test PROPERTIES LABELS fast)
endif()

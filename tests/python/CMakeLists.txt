# The front-end tests (added by the top-level CMakeLists.txt after octave/): tests/python
# (pytest over the ctypes package python/dynsim) and tests/octave (the MEX interface in
# octave/), both against c_reference, a C program over the same public API. They return 77
# (skipped) when pytest/numpy or Octave are missing; scripts/deps.sh installs them.
add_executable(c_reference c_reference.c)
set_target_properties(c_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_include_directories(c_reference PRIVATE ${CMAKE_SOURCE_DIR}/c_api)
target_link_libraries(c_reference PRIVATE dynsim m)
# Not in sanitizer builds: an instrumented libdynsim cannot be loaded into /usr/bin/python3 or
# Octave, which are not linked with the sanitizer runtime.
if(NOT DYN_SANITIZE AND NOT DYN_TSAN)
  foreach(fe python octave)
    add_test(NAME ${fe}/frontend COMMAND bash ${CMAKE_SOURCE_DIR}/tests/${fe}/run.sh
             $<TARGET_FILE:c_reference> $<TARGET_FILE_DIR:dynsim> WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(${fe}/frontend PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS slow
                         ENVIRONMENT "DYN_BUILD_DIR=${CMAKE_BINARY_DIR}")
  endforeach()
endif()

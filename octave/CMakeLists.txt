# The Octave MEX interface, built into build/octave when mkoctfile (Debian liboctave-dev) is
# found: dynsim_mex.mex plus the documented M-files (copied beside it), so that
# addpath('build/octave') is all a user needs. MATLAB users build dynsim_mex.c with `mex`.
# Not in sanitizer builds (Octave cannot load an instrumented library).
find_program(DYN_MKOCTFILE mkoctfile)
if(DYN_MKOCTFILE AND NOT DYN_SANITIZE AND NOT DYN_TSAN)
  set(out_dir ${CMAKE_BINARY_DIR}/octave)
  file(GLOB mfiles CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.m)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/c_api/*.h)
  add_custom_command(
    OUTPUT ${out_dir}/dynsim_mex.mex
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${mfiles} ${out_dir}
    COMMAND ${DYN_MKOCTFILE} --mex -I${CMAKE_SOURCE_DIR}/c_api -L$<TARGET_FILE_DIR:dynsim>
            -ldynsim -Wl,-rpath,$<TARGET_FILE_DIR:dynsim> -o ${out_dir}/dynsim_mex.mex
            ${CMAKE_CURRENT_SOURCE_DIR}/dynsim_mex.c
    DEPENDS dynsim_mex.c ${mfiles} ${headers} dynsim
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "mkoctfile --mex dynsim_mex.c")
  add_custom_target(dynsim_octave ALL DEPENDS ${out_dir}/dynsim_mex.mex)
endif()

# libFuzzer targets (configured only with -DDYN_FUZZ=ON; needs clang). Each reader fuzz_<format>
# links its own copy of the C readers (src/common, src/io) built with coverage
# instrumentation, so the normal dynsim_core stays uninstrumented. Run them with
# scripts/fuzz.sh (seed corpora in tests/fuzz/corpus/<format>/).
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DYN_FUZZ=ON needs clang (CMAKE_C_COMPILER=clang)")
endif()

file(GLOB DYN_FUZZ_CORE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/src/common/*.c ${CMAKE_SOURCE_DIR}/src/io/*.c
     ${CMAKE_SOURCE_DIR}/src/io/*.cpp)
add_library(dynsim_fuzz_core STATIC ${DYN_FUZZ_CORE_SOURCES})
target_include_directories(dynsim_fuzz_core PUBLIC ${CMAKE_SOURCE_DIR}/c_api PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(dynsim_fuzz_core PRIVATE dragonbox::dragonbox) # src/io/fmt_double.cpp
target_compile_options(dynsim_fuzz_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_link_libraries(dynsim_fuzz_core PUBLIC m)

foreach(fmt jnt msl mot ktx params)
  add_executable(fuzz_${fmt} fuzz_${fmt}.c)
  set_target_properties(fuzz_${fmt} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  target_compile_options(fuzz_${fmt} PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(fuzz_${fmt} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${fmt} PRIVATE dynsim_fuzz_core)
endforeach()

# Past the readers: model assembly + a 10 ms forward run (fuzz_model), a params run against the
# kick model (fuzz_run). They link the whole library (Simbody, uninstrumented) after the
# instrumented readers, whose definitions the executable then uses (coverage of the readers,
# crash and hang detection everywhere).
foreach(t model run)
  add_executable(fuzz_${t} fuzz_${t}.c)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  target_compile_definitions(fuzz_${t} PRIVATE DYN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${t} PRIVATE dynsim_fuzz_core dynsim)
endforeach()

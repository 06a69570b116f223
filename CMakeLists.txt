cmake_minimum_required(VERSION 3.18)
project(dynsim VERSION 0.1.0 LANGUAGES C CXX)

# ---- options -------------------------------------------------------------------------------
option(DYN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(DYN_TSAN "Build with ThreadSanitizer" OFF)
option(DYN_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(DYN_BENCHMARKS "Build the benchmark programs" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
# Simbody 3.7 headers fail under C++20 (docs/model.md#simbody-cxx17).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# CRASH pitfall (docs/model.md#simbody-ndebug): Debian's Simbody was built without NDEBUG and
# StateImpl.h changes layout under NDEBUG. Never define it anywhere in this project.
foreach(v CMAKE_C_FLAGS_RELEASE CMAKE_C_FLAGS_RELWITHDEBINFO CMAKE_C_FLAGS_MINSIZEREL
          CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_FLAGS_RELWITHDEBINFO CMAKE_CXX_FLAGS_MINSIZEREL)
  string(REPLACE "-DNDEBUG" "" ${v} "${${v}}")
endforeach()
# C at -O3 (the right-hand side's paths, kinematics and muscle model, CVODE's per-step
# arithmetic): the 1-s kick takes 3.7 % fewer instructions than at -O2 with the same bits (no
# -ffast-math, and baseline x86-64 has no FMA to contract into; the lab and body40 outputs are
# cmp-identical). C++ (the shim over Simbody, built -O2 by Debian) stays at -O2.
string(REPLACE "-O2" "-O3" CMAKE_C_FLAGS_RELEASE "${CMAKE_C_FLAGS_RELEASE}")
string(REPLACE "-O2" "-O3" CMAKE_C_FLAGS_RELWITHDEBINFO "${CMAKE_C_FLAGS_RELWITHDEBINFO}")
string(REPLACE "-O3" "-O2" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")

add_compile_options(-Wall -Wextra -Wno-unused-parameter $<$<COMPILE_LANGUAGE:CXX>:-Wno-array-bounds>)
if(DYN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DYN_TSAN)
  add_compile_options(-fsanitize=thread)
  add_link_options(-fsanitize=thread)
endif()

find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(SUNDIALS 6 REQUIRED CONFIG COMPONENTS cvode)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
include(GNUInstallDirs)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
# pagmo 2 (Debian libpagmo-dev): CMA-ES of the excitation search (src/tools/cmaes_pagmo.cpp)
find_package(pagmo REQUIRED CONFIG)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# Dragonbox (Debian libdragonbox-dev, header only): the shortest round-trip digits of the
# writers' numbers (src/io/fmt_double.cpp), the bytes strfromd gave at a small share of the cost
find_package(dragonbox REQUIRED CONFIG)

# ---- the library: one set of objects, built shared and static ------------------------------
# Every library source compiles with hidden visibility; only declarations marked DYN_API in
# c_api/*.h (dynsim.h defines it) are exported from libdynsim.so (tests/install/symbols.sh).
# dynsim_core: the plain C part (formats, functions, muscle math; no Simbody).
# dynsim_engine: the C++ shim over Simbody and the C tools over the public API.
file(GLOB DYN_CORE_SOURCES CONFIGURE_DEPENDS
     src/common/*.c src/io/*.c src/io/*.cpp src/muscle/*.c src/model/*.c src/sim/*.c)
add_library(dynsim_core OBJECT ${DYN_CORE_SOURCES})
target_include_directories(dynsim_core PUBLIC c_api PRIVATE src)
target_link_libraries(dynsim_core PRIVATE dragonbox::dragonbox)

# ---- CVODE driver, isolated (docs/model.md#simbody-sundials-clash) -------------
file(GLOB DYN_CVODE_SOURCES CONFIGURE_DEPENDS src/sim/cvode/*.c)
if(DYN_CVODE_SOURCES)
  add_library(dynsim_cvode SHARED ${DYN_CVODE_SOURCES})
  set_target_properties(dynsim_cvode PROPERTIES C_VISIBILITY_PRESET hidden
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  target_include_directories(dynsim_cvode PRIVATE src/sim/cvode)
  target_link_libraries(dynsim_cvode PRIVATE SUNDIALS::cvode_static SUNDIALS::nvecserial_static
                        SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static
                        "-Wl,--exclude-libs,ALL")
  # sparse direct solver for big models (issue 12 lever 4), when SUNDIALS was built with KLU
  if(TARGET SUNDIALS::sunlinsolklu_static AND TARGET SUNDIALS::sunmatrixsparse_static)
    target_link_libraries(dynsim_cvode PRIVATE SUNDIALS::sunlinsolklu_static
                          SUNDIALS::sunmatrixsparse_static)
    target_compile_definitions(dynsim_cvode PRIVATE DYN_CV_HAVE_KLU)
  endif()
endif()

file(GLOB DYN_SHIM_SOURCES CONFIGURE_DEPENDS c_api/shim/*.cpp)
file(GLOB DYN_TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.c)
add_library(dynsim_engine OBJECT ${DYN_SHIM_SOURCES} ${DYN_TOOL_SOURCES})
target_include_directories(dynsim_engine PUBLIC c_api PRIVATE src c_api/shim)
target_link_libraries(dynsim_engine PRIVATE SimTKsimbody PkgConfig::NLOPT)
set_target_properties(dynsim_core dynsim_engine PROPERTIES C_VISIBILITY_PRESET hidden
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# ---- pagmo, in a module of its own (src/tools/cmaes_glue.h) ----------------------------------
# libpagmo's load (static initialisers, boost, TBB) costs ~50 ms per process; libdynsim opens
# this module only when the excitation search first runs CMA-ES (src/tools/cmaes_load.c), so
# every other command and every program linking libdynsim starts without it.
add_library(dynsim_pagmo SHARED src/tools/cmaes_pagmo.cpp)
target_include_directories(dynsim_pagmo PRIVATE src)
target_link_libraries(dynsim_pagmo PRIVATE Pagmo::pagmo)
set_target_properties(dynsim_pagmo PROPERTIES CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR} LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_compile_definitions(dynsim_engine PRIVATE
                           DYN_PAGMO_MODULE="$<TARGET_SONAME_FILE_NAME:dynsim_pagmo>"
                           DYN_PAGMO_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}"
                           DYN_PAGMO_BUILD_DIR="${CMAKE_BINARY_DIR}/lib")
add_dependencies(dynsim_engine dynsim_pagmo) # whatever links libdynsim has the module built

# Eigen (inside pagmo's headers) decides how it allocates from __SANITIZE_ADDRESS__: under ASan
# our inline copies of pagmo::cmaes would allocate with Eigen's hand-made alignment while
# Debian's libpagmo (built without ASan) frees with plain free(). Keep the library's choice.
if(DYN_SANITIZE)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/tools/cmaes_pagmo.cpp PROPERTIES
                              COMPILE_OPTIONS "-U__SANITIZE_ADDRESS__")
endif()
set(DYN_LIB_OBJECTS $<TARGET_OBJECTS:dynsim_core> $<TARGET_OBJECTS:dynsim_engine>)
set(DYN_LIB_DEPS SimTKsimbody Threads::Threads PkgConfig::NLOPT ${CMAKE_DL_LIBS} m)
if(TARGET dynsim_cvode)
  list(APPEND DYN_LIB_DEPS dynsim_cvode)
endif()
# the shared library users link (-ldynsim, dynsim::dynsim); Simbody & co. stay private
add_library(dynsim SHARED ${DYN_LIB_OBJECTS})
set_target_properties(dynsim PROPERTIES VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR} LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      INSTALL_RPATH "$ORIGIN")
target_include_directories(dynsim INTERFACE $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/c_api>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/dynsim>)
target_link_libraries(dynsim PRIVATE ${DYN_LIB_DEPS} "-Wl,--exclude-libs,ALL"
                      "-Wl,--version-script=${CMAKE_SOURCE_DIR}/cmake/dynsim.map")
set_property(TARGET dynsim APPEND PROPERTY LINK_DEPENDS ${CMAKE_SOURCE_DIR}/cmake/dynsim.map)
# the same objects as libdynsim.a; its hidden symbols still link statically, so the white-box
# tests of src/ internals link this one (tests/CMakeLists.txt)
add_library(dynsim_static STATIC ${DYN_LIB_OBJECTS})
set_target_properties(dynsim_static PROPERTIES OUTPUT_NAME dynsim
                      ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(dynsim_static INTERFACE $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/c_api>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/dynsim>)
target_link_libraries(dynsim_static PUBLIC ${DYN_LIB_DEPS})

# ---- the CLI: an ordinary client of c_api/*.h ------------------------------------------------
file(GLOB DYN_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.c)
add_executable(dynsim_cli ${DYN_CLI_SOURCES})
set_target_properties(dynsim_cli PROPERTIES OUTPUT_NAME dynsim
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
                      INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(dynsim_cli PRIVATE dynsim Threads::Threads m ${CMAKE_DL_LIBS})
# The drawing of 'dynsim animate' (cairo; giflib, Debian libgif-dev, for -o kick.gif) is a
# module the CLI opens only for that command (src/cli/anim_load.c): linked into the program,
# cairo, X11, fontconfig, freetype and giflib were loaded by every command, about a third of
# a `dynsim run`'s start-up.
find_library(GIF_LIB gif REQUIRED)
file(GLOB DYN_DRAW_SOURCES CONFIGURE_DEPENDS src/cli/draw/*.c)
add_library(dynsim_draw MODULE ${DYN_DRAW_SOURCES})
set_target_properties(dynsim_draw PROPERTIES C_VISIBILITY_PRESET hidden
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(dynsim_draw PRIVATE src/cli src/cli/draw)
target_link_libraries(dynsim_draw PRIVATE dynsim PkgConfig::CAIRO ${GIF_LIB} m)
target_compile_definitions(dynsim_cli PRIVATE
                           DYN_DRAW_MODULE="$<TARGET_FILE_NAME:dynsim_draw>"
                           DYN_DRAW_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}"
                           DYN_DRAW_BUILD_DIR="${CMAKE_BINARY_DIR}/lib"
                           DYN_DRAW_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
add_dependencies(dynsim_cli dynsim_draw)

# ---- install: lib, headers (include/dynsim/), CLI, dynsimConfig.cmake, dynsim.pc ----------
file(GLOB DYN_PUBLIC_HEADERS CONFIGURE_DEPENDS c_api/*.h)
# dynsim::dynsim is the shared library; libdynsim.a is for `pkg-config --static` users (its
# Simbody, NLopt and libdynsim_cvode dependencies are in dynsim.pc's Libs.private)
install(TARGETS dynsim EXPORT dynsimTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS dynsim_static ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(TARGET dynsim_cvode)
  install(TARGETS dynsim_cvode EXPORT dynsimTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endif()
install(TARGETS dynsim_pagmo LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS dynsim_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS dynsim_draw LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${DYN_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dynsim)
set(DYN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dynsim)
install(EXPORT dynsimTargets NAMESPACE dynsim:: DESTINATION ${DYN_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/dynsimConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/dynsimConfig.cmake INSTALL_DESTINATION ${DYN_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/dynsimConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/dynsimConfig.cmake ${CMAKE_BINARY_DIR}/dynsimConfigVersion.cmake
        DESTINATION ${DYN_CMAKE_DIR})
# dynsim.pc finds its prefix from its own place (${pcfiledir}), so `cmake --install --prefix`
# anywhere gives a working file
file(RELATIVE_PATH DYN_PC_TO_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(cmake/dynsim.pc.in ${CMAKE_BINARY_DIR}/dynsim.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/dynsim.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---- tests -----------------------------------------------------------------------------------
enable_testing()
add_subdirectory(tests)

if(DYN_BENCHMARKS AND EXISTS ${CMAKE_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
# Octave/MATLAB MEX interface (octave/, built when mkoctfile is found) and the front-end tests
add_subdirectory(octave)
add_subdirectory(tests/python)
if(DYN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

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
# Simbody 3.7 headers fail under C++20 (simbody-notes.md, Build 2).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# CRASH pitfall (simbody-notes.md, Build 3): Debian's Simbody was built without NDEBUG and
# StateImpl.h changes layout under NDEBUG. Never define it anywhere in this project.
foreach(v CMAKE_C_FLAGS_RELEASE CMAKE_C_FLAGS_RELWITHDEBINFO CMAKE_C_FLAGS_MINSIZEREL
          CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_FLAGS_RELWITHDEBINFO CMAKE_CXX_FLAGS_MINSIZEREL)
  string(REPLACE "-DNDEBUG" "" ${v} "${${v}}")
endforeach()
string(REPLACE "-O3" "-O2" CMAKE_C_FLAGS_RELEASE "${CMAKE_C_FLAGS_RELEASE}")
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
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
# pagmo 2 (Debian libpagmo-dev): CMA-ES of the excitation search (src/tools/cmaes_pagmo.cpp)
find_package(pagmo REQUIRED CONFIG)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

# ---- plain C core: formats, functions, muscle math (no Simbody) ------------------------------
file(GLOB DYN_CORE_SOURCES CONFIGURE_DEPENDS
     src/common/*.c src/io/*.c src/muscle/*.c)
add_library(dynsim_core STATIC ${DYN_CORE_SOURCES})
target_include_directories(dynsim_core PUBLIC c_api PRIVATE src)
target_link_libraries(dynsim_core PUBLIC m)

# ---- CVODE driver, isolated (simbody-notes.md, Build 4: SUNDIALS symbol clash) -------------
file(GLOB DYN_CVODE_SOURCES CONFIGURE_DEPENDS c_api/shim/cvode/*.c)
if(DYN_CVODE_SOURCES)
  add_library(dynsim_cvode SHARED ${DYN_CVODE_SOURCES})
  set_target_properties(dynsim_cvode PROPERTIES C_VISIBILITY_PRESET hidden
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  target_include_directories(dynsim_cvode PRIVATE c_api/shim/cvode)
  target_link_libraries(dynsim_cvode PRIVATE SUNDIALS::cvode_static SUNDIALS::nvecserial_static
                        SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static
                        "-Wl,--exclude-libs,ALL")
endif()

# ---- the library: C++ shim over Simbody + C tools over the public API ----------------------
file(GLOB DYN_SHIM_SOURCES CONFIGURE_DEPENDS c_api/shim/*.cpp)
file(GLOB DYN_TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.c src/tools/*.cpp)
add_library(dynsim SHARED ${DYN_SHIM_SOURCES} ${DYN_TOOL_SOURCES})
set_target_properties(dynsim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
target_include_directories(dynsim PUBLIC c_api PRIVATE src c_api/shim)
target_link_libraries(dynsim PUBLIC dynsim_core PRIVATE SimTKsimbody Threads::Threads PkgConfig::NLOPT
                      Pagmo::pagmo)
if(TARGET dynsim_cvode)
  target_link_libraries(dynsim PRIVATE dynsim_cvode)
  target_include_directories(dynsim PRIVATE c_api/shim/cvode)
endif()

# ---- the CLI: an ordinary client of c_api/*.h ------------------------------------------------
file(GLOB DYN_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.c)
add_executable(dynsim_cli ${DYN_CLI_SOURCES})
set_target_properties(dynsim_cli PROPERTIES OUTPUT_NAME dynsim
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(dynsim_cli PRIVATE c_api)
target_link_libraries(dynsim_cli PRIVATE dynsim PkgConfig::CAIRO Threads::Threads m)
# giflib (Debian libgif-dev) encodes 'dynsim animate -o kick.gif' (src/cli/anim_gif.c)
find_library(GIF_LIB gif REQUIRED)
target_link_libraries(dynsim_cli PRIVATE ${GIF_LIB})

# ---- tests -----------------------------------------------------------------------------------
enable_testing()
add_subdirectory(tests)

if(DYN_BENCHMARKS AND EXISTS ${CMAKE_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
if(DYN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

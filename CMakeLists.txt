cmake_minimum_required(VERSION 3.18)
project(granseg VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -pedantic -Wshadow -Wstrict-prototypes
                    -Wmissing-prototypes)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(GS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP COMPONENTS C)
find_package(Threads REQUIRED)
find_package(MPI COMPONENTS C) # optional: granseg sweep under mpirun
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl) # granseg dem: eq. 2.3 fit
find_package(ZLIB REQUIRED)                         # granseg dem: gzip dumps
find_library(GIF_LIBRARY gif REQUIRED)
find_path(GIF_INCLUDE_DIR gif_lib.h REQUIRED)

# libgranseg: the objects are compiled once (position independent) and
# packed into a shared library (granseg::granseg, libgranseg.so.0) and a
# static one (granseg::granseg_static, libgranseg.a).  GSL (CMake's FindGSL:
# GSL::gsl, a target the installed config file can find again), libm and
# OpenMP are private: callers of the shared library link only -lgranseg;
# the static archive carries them as link-only dependencies.
find_package(GSL REQUIRED)
# SuiteSparse KLU and UMFPACK (Debian libsuitesparse-dev): the steady
# solver's sparse LU (src/steady.c); Debian ships no CMake package for them
find_library(UMFPACK_LIBRARY NAMES umfpack REQUIRED)
find_library(KLU_LIBRARY NAMES klu REQUIRED)
find_path(UMFPACK_INCLUDE_DIR suitesparse/umfpack.h REQUIRED)
# ARPACK (Debian libarpack2-dev, its ISO C binding): the slowest modes of the
# linearised step map (gs_sim_relaxation)
find_library(ARPACK_LIBRARY NAMES arpack REQUIRED)
find_path(ARPACK_INCLUDE_DIR arpack/arpack.h REQUIRED)
include(GNUInstallDirs)
set(GS_LIB_SOURCES src/flow.c src/grid.c src/segdiff.c src/sim.c src/params.c src/multi.c
                   src/accuracy.c src/physics.c src/remap.c src/lobes.c
                   src/schedule.c src/steady.c src/drum.c
                   src/drumlayer.c)
set(GS_LIB_DEPS GSL::gsl ${KLU_LIBRARY} ${UMFPACK_LIBRARY} ${ARPACK_LIBRARY} m)
if(OpenMP_C_FOUND)
  list(APPEND GS_LIB_DEPS OpenMP::OpenMP_C)
endif()
add_library(granseg_objects OBJECT ${GS_LIB_SOURCES})
set_target_properties(granseg_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(granseg_objects PRIVATE include src ${UMFPACK_INCLUDE_DIR})
target_link_libraries(granseg_objects PRIVATE ${GS_LIB_DEPS})

add_library(granseg_shared SHARED $<TARGET_OBJECTS:granseg_objects>)
add_library(granseg_static STATIC $<TARGET_OBJECTS:granseg_objects>)
foreach(t granseg_shared granseg_static)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${t} PRIVATE ${GS_LIB_DEPS})
endforeach()
set_target_properties(granseg_shared PROPERTIES OUTPUT_NAME granseg EXPORT_NAME granseg
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
set_target_properties(granseg_static PROPERTIES OUTPUT_NAME granseg
                      EXPORT_NAME granseg_static POSITION_INDEPENDENT_CODE ON)
# The shared library exports exactly the functions granseg.h declares (read
# from the header at configure time); the internal gs_ functions of
# src/gs_internal.h stay local, so they are not part of the ABI.
file(READ ${PROJECT_SOURCE_DIR}/include/granseg.h gs_header)
string(REGEX MATCHALL "gs_[a-z0-9_]+[ ]*\\(" gs_public "${gs_header}")
string(REGEX REPLACE "[ ]*\\(" "" gs_public "${gs_public}")
list(REMOVE_DUPLICATES gs_public)
list(SORT gs_public)
list(JOIN gs_public ";\n    " gs_public)
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/granseg.map
     CONTENT "{\n  global:\n    @gs_public@;\n  local: *;\n};\n" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS include/granseg.h)
target_link_options(granseg_shared PRIVATE
                    "LINKER:--version-script=${PROJECT_BINARY_DIR}/granseg.map")
set_property(TARGET granseg_shared APPEND PROPERTY LINK_DEPENDS
             ${PROJECT_BINARY_DIR}/granseg.map)
add_library(granseg::granseg ALIAS granseg_shared)
add_library(granseg::granseg_static ALIAS granseg_static)

# In-tree consumers (tool, tests, bench) link `granseg`: the static library
# plus what they used to inherit from it (GSL, libm, OpenMP compile flags).
add_library(granseg INTERFACE)
target_link_libraries(granseg INTERFACE granseg_static PkgConfig::GSL ${KLU_LIBRARY} ${UMFPACK_LIBRARY} ${ARPACK_LIBRARY} m)
if(OpenMP_C_FOUND)
  target_link_libraries(granseg INTERFACE OpenMP::OpenMP_C)
endif()

# drawing (cairo, giflib), the picture commands and the tool's file layer
# (io_*.c: CSV, HDF5, gs_params, atomic files), shared with the tests
add_library(granseg_draw STATIC tools/granseg/plot.c tools/granseg/plotcmd.c
                                tools/granseg/figures.c tools/granseg/cli.c
                                tools/granseg/io_csv.c tools/granseg/io_h5.c
                                tools/granseg/io_file.c tools/granseg/io_params.c)
target_include_directories(granseg_draw PUBLIC tools/granseg ${GIF_INCLUDE_DIR}
                                        PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(granseg_draw PUBLIC granseg PkgConfig::CAIRO ${GIF_LIBRARY}
                                   ${HDF5_C_LIBRARIES})

# DEM dumps and calibration (granseg dem), shared with the tests
# DEM calibration, plus the tool's JSON file reader it shares with main.c
add_library(granseg_dem STATIC tools/granseg/dem_dump.c tools/granseg/dem_calib.c
            tools/granseg/dem_detect.c
                               tools/granseg/json.c)
target_include_directories(granseg_dem PUBLIC tools/granseg)
target_link_libraries(granseg_dem PUBLIC granseg_draw granseg PkgConfig::GSL PkgConfig::CJSON
                                         ZLIB::ZLIB)

# the commands of the tool (all but main.c), shared with the fuzzers
add_library(granseg_cli_lib STATIC tools/granseg/run_opts.c tools/granseg/run_cmd.c tools/granseg/multi_cmd.c
                                   tools/granseg/drum_cmd.c
                                   tools/granseg/steady_cmd.c
                                   tools/granseg/physical.c tools/granseg/analyze.c
                                   tools/granseg/checkpoint.c
                                   tools/granseg/output.c
                                   tools/granseg/sweep_cmd.c tools/granseg/sweep_driver.c
                                   tools/granseg/sweep.c tools/granseg/sweep_cases.c
                                   tools/granseg/sweep_journal.c tools/granseg/sweep_mpi.c
                                   tools/granseg/dem_cmd.c tools/granseg/dem_deck.c
                                   tools/granseg/dem_compare.c)
target_include_directories(granseg_cli_lib PUBLIC tools/granseg PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(granseg_cli_lib PUBLIC granseg_dem granseg_draw granseg ${HDF5_C_LIBRARIES}
                                             PkgConfig::CJSON Threads::Threads)
if(MPI_C_FOUND)
  target_compile_definitions(granseg_cli_lib PRIVATE GS_HAVE_MPI)
  target_link_libraries(granseg_cli_lib PUBLIC MPI::MPI_C)
endif()

add_executable(granseg_cli tools/granseg/main.c)
set_target_properties(granseg_cli PROPERTIES OUTPUT_NAME granseg)
target_link_libraries(granseg_cli PRIVATE granseg_cli_lib)

# Debian's Python (the one python3-numpy serves; a pyenv python3 first on
# PATH has none): the Python package's tests and its install directory
find_program(GS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT GS_PYTHON)
  find_program(GS_PYTHON NAMES python3)
endif()

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)

# cmake --install: header, both libraries, the tool, granseg.pc, the CMake package
include(cmake/install.cmake)

# The library and the tool are also -Wconversion clean (implicit narrowing or
# sign changes are bugs there); the tests and benchmarks, which convert
# counts to doubles all the time for printing, are held to the flags above.
foreach(t granseg_objects granseg_draw granseg_dem granseg_cli_lib granseg_cli)
  target_compile_options(${t} PRIVATE -Wconversion)
endforeach()

# Tests: plain C programs run by ctest; each prints its checks and exits
# non-zero on any failure.
set(GS_TESTS test_column test_flow test_advection test_sim test_paper test_errbar
             test_physics test_modulated test_fill test_schedule test_steady test_polygon test_law test_law_named test_multi
             test_drum test_drum_symmetry test_drumlayer test_drumchord test_api_contracts)
foreach(t ${GS_TESTS})
  add_executable(${t} ${t}.c)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${t} PRIVATE granseg)
  add_test(NAME ${t} COMMAND ${t})
endforeach()
set_tests_properties(test_paper PROPERTIES TIMEOUT 1500)
# fields.h5, checkpoints and --resume of the drum and N-species runs
add_test(NAME test_solver_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_solver_outputs.sh
                                   $<TARGET_FILE:granseg_cli> $<TARGET_FILE:h5poke>)
set_tests_properties(test_solver_outputs PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME test_drum_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_drum_cli.sh
                                    $<TARGET_FILE:granseg_cli>)
add_test(NAME test_drum_movie COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_drum_movie.sh
                                      $<TARGET_FILE:granseg_cli>)
# the pictures and numbers of docs/gallery.md's "Other segregation laws"
add_test(NAME test_gallery_laws COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_gallery_laws.sh
                                        $<TARGET_FILE:granseg_cli>)
set_tests_properties(test_gallery_laws PROPERTIES TIMEOUT 600)
# the pictures and lines of docs/gallery.md's "Non-circular drums", at grid 16
add_test(NAME test_gallery_drums COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_gallery_drums.sh
                                         $<TARGET_FILE:granseg_cli>)
add_test(NAME test_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh
                               $<TARGET_FILE:granseg_cli>)
add_test(NAME test_cli_conventions
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_conventions.sh $<TARGET_FILE:granseg_cli>)
add_test(NAME test_steady_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_steady_cli.sh
                                      $<TARGET_FILE:granseg_cli>)
add_test(NAME test_robust COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_robust.sh
                                  $<TARGET_FILE:granseg_cli>)
# hostile inputs (issue 19): damaged checkpoints and fields.h5 (made with
# h5poke, a test-only helper), bad files and values
add_executable(h5poke h5poke.c)
target_include_directories(h5poke PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(h5poke PRIVATE ${HDF5_C_LIBRARIES})
# SIGINT/SIGTERM during the grid build, the steady solve and a sweep's build
add_test(NAME test_signals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_signals.sh
         $<TARGET_FILE:granseg_cli>)
set_tests_properties(test_signals PROPERTIES TIMEOUT 400)
add_test(NAME test_hostile COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile.sh
                                   $<TARGET_FILE:granseg_cli> $<TARGET_FILE:h5poke>)
set_tests_properties(test_hostile PROPERTIES TIMEOUT 300)

# granseg sweep: input handling, resume after SIGKILL/SIGTERM, figures 10-11
# (reduced), and MPI (skipped, exit 77, when MPI was not found).
add_executable(sweep_check sweep_check.c)
target_link_libraries(sweep_check PRIVATE m)
add_test(NAME test_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.sh
                                 $<TARGET_FILE:granseg_cli>)
add_test(NAME test_sweep_resume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_resume.sh
                 $<TARGET_FILE:granseg_cli>)
add_test(NAME test_sweep_paper
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_paper.sh
                 $<TARGET_FILE:granseg_cli> $<TARGET_FILE:sweep_check>)
if(MPI_C_FOUND)
  set(GS_MPIEXEC ${MPIEXEC_EXECUTABLE})
else()
  set(GS_MPIEXEC "")
endif()
add_test(NAME test_sweep_mpi
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_mpi.sh
                 $<TARGET_FILE:granseg_cli> "${GS_MPIEXEC}")
set_tests_properties(test_sweep_mpi PROPERTIES SKIP_RETURN_CODE 77)
set_tests_properties(test_sweep_paper test_sweep_resume PROPERTIES TIMEOUT 300)
add_executable(test_plot test_plot.c)
target_link_libraries(test_plot PRIVATE granseg_draw)
add_test(NAME test_plot COMMAND test_plot)
# the tool's CSV reader (tools/granseg/io_csv.c)
add_executable(test_csv test_csv.c)
target_link_libraries(test_csv PRIVATE granseg_draw)
add_test(NAME test_csv COMMAND test_csv)
# the gs_params serialisation (JSON, HDF5 attributes) and the HDF5 helper
add_executable(test_io test_io.c)
target_include_directories(test_io PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(test_io PRIVATE granseg_dem)
add_test(NAME test_io COMMAND test_io)
add_test(NAME test_plot_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_cli.sh
                                    $<TARGET_FILE:granseg_cli>)
set_tests_properties(test_plot_cli PROPERTIES TIMEOUT 900)
# every figure of `granseg figures --quick` in PNG, PDF and SVG, checked as
# files (poppler-utils, libxml2-utils; skipped without them)
add_test(NAME test_figures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.sh
                                   $<TARGET_FILE:granseg_cli>)
set_tests_properties(test_figures PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

# granseg dem: calibration on synthetic grains (known field, delta0, D), and a
# LIGGGHTS smoke run (skipped, exit 77, when liggghts is not installed)
add_executable(test_dem test_dem.c)
target_link_libraries(test_dem PRIVATE granseg_dem)
add_test(NAME test_dem COMMAND test_dem)
add_test(NAME test_dem_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_dem_cli.sh
                                   $<TARGET_FILE:granseg_cli>)
add_test(NAME test_dem_liggghts
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_dem_liggghts.sh $<TARGET_FILE:granseg_cli>)
set_tests_properties(test_dem_liggghts PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# the Python package (python/, ctypes over libgranseg.so) and its pytest suite,
# with Debian's interpreter (the one python3-numpy/-pytest serve), not a pyenv
# python3 first on PATH.  Not in the sanitizer build: a Python process cannot
# load an ASan-instrumented library without preloading the runtime.
# (GS_PYTHON: found in the top-level CMakeLists.txt)
if(GS_PYTHON AND NOT GS_SANITIZE)
  add_test(NAME test_python
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_python.sh ${GS_PYTHON}
                   $<TARGET_FILE:granseg_shared> $<TARGET_FILE:granseg_cli>)
  set_tests_properties(test_python PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  # examples/quickstart.ipynb, executed by jupyter nbconvert
  add_test(NAME test_notebook COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_notebook.sh
                                      $<TARGET_FILE:granseg_shared>)
  set_tests_properties(test_notebook PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
# fields.xmf opened by ParaView's reader (skipped without pvpython)
add_test(NAME test_paraview COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_paraview.sh
                                    $<TARGET_FILE:granseg_cli>)
set_tests_properties(test_paraview PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)
# dem calibrate on synthetic dump sets (tests/dem_synth.c, no LIGGGHTS): frame
# order, uneven spacing, split files, dt, other frames and senses
add_executable(dem_synth dem_synth.c)
target_link_libraries(dem_synth PRIVATE granseg)
add_test(NAME test_dem_frames COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_dem_frames.sh
                                      $<TARGET_FILE:granseg_cli> $<TARGET_FILE:dem_synth>)
set_tests_properties(test_dem_frames PROPERTIES TIMEOUT 600)
if(GS_SANITIZE)
  get_property(gs_all_tests DIRECTORY PROPERTY TESTS)
  set_tests_properties(${gs_all_tests} PROPERTIES ENVIRONMENT
                       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endif()
add_test(NAME test_omega COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_omega.sh
                                 $<TARGET_FILE:granseg_cli>)
set_tests_properties(test_omega PROPERTIES TIMEOUT 600)

# The installed library as a caller sees it (cmake --install into a scratch
# prefix; examples/api_example.c via pkg-config, pkg-config --static and the
# examples/ CMake project), and the usage example in granseg.h's top comment
# compiled as written.  test_install skips (77) under GS_SANITIZE.
add_test(NAME test_install
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_C_COMPILER} $<BOOL:${GS_SANITIZE}>)
set_tests_properties(test_install PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "CMAKE=${CMAKE_COMMAND}")
add_test(NAME test_header_example
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_header_example.sh
                 ${PROJECT_SOURCE_DIR}/include/granseg.h ${CMAKE_C_COMPILER}
                 $<TARGET_FILE_DIR:granseg_shared> $<BOOL:${GS_SANITIZE}>)
# libFuzzer targets on the tool's parsers, linked with granseg_cli_lib
# (tests/fuzz/run.sh configures a clang build with -DGS_FUZZ=ON)
option(GS_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(GS_FUZZ)
  foreach(t args cases files csv h5)
    add_executable(fuzz_${t} fuzz/fuzz_${t}.c)
    target_link_libraries(fuzz_${t} PRIVATE granseg_cli_lib)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # fuzz_h5 edits HDF5 files itself (the structure-aware target)
  target_include_directories(fuzz_h5 PRIVATE ${HDF5_C_INCLUDE_DIRS})
endif()

# Benchmarks (make bench, make convergence); never part of the test run.
foreach(b bench convergence cartesian soak accuracy multi drum phase_layer)
  add_executable(gs_${b} ${b}.c)
  target_include_directories(gs_${b} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(gs_${b} PRIVATE granseg)
endforeach()

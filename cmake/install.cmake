# Install rules for libgranseg (included from the top-level CMakeLists.txt).
#
#   include/granseg.h                       the one public header
#   lib/libgranseg.so.0.1.0, .so.0, .so     shared library, SONAME libgranseg.so.0
#   lib/libgranseg.a                        static library (position independent)
#   bin/granseg                             the command-line tool
#   lib/pkgconfig/granseg.pc                pkg-config (relocatable: ${pcfiledir})
#   lib/cmake/granseg/                      find_package(granseg): granseg::granseg
#                                           (shared), granseg::granseg_static
#   lib/python3.X/dist-packages/granseg/    the Python package (python/granseg), X of
#                                           GS_PYTHON: on Debian's sys.path for the
#                                           prefix /usr/local (GS_PYTHON_DIR overrides);
#                                           it finds ../../../libgranseg.so.0 itself
include(CMakePackageConfigHelpers)
set(GS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/granseg)

install(TARGETS granseg_shared EXPORT granseg-targets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS granseg_static EXPORT granseg-static-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/granseg.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS granseg_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(GS_PY_VER python3)
if(GS_PYTHON)
  execute_process(COMMAND ${GS_PYTHON} -c "import sys; print('python%d.%d' % sys.version_info[:2])"
                  OUTPUT_VARIABLE GS_PY_VER OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT GS_PY_VER)
    set(GS_PY_VER python3)
  endif()
endif()
set(GS_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/${GS_PY_VER}/dist-packages CACHE STRING
    "where cmake --install puts the Python package granseg (relative: under the prefix)")
install(DIRECTORY python/granseg DESTINATION ${GS_PYTHON_DIR} PATTERN __pycache__ EXCLUDE)

# two export sets: the shared library needs nothing from its callers, the
# static one needs GSL and OpenMP targets, which the config file finds first
install(EXPORT granseg-targets NAMESPACE granseg:: DESTINATION ${GS_CMAKE_DIR})
install(EXPORT granseg-static-targets NAMESPACE granseg:: DESTINATION ${GS_CMAKE_DIR})
if(OpenMP_C_FOUND)
  set(GS_HAVE_OPENMP 1)
else()
  set(GS_HAVE_OPENMP 0)
endif()
configure_package_config_file(cmake/granseg-config.cmake.in
  ${PROJECT_BINARY_DIR}/granseg-config.cmake INSTALL_DESTINATION ${GS_CMAKE_DIR})
# 0.x: a new minor version may break the API
write_basic_package_version_file(${PROJECT_BINARY_DIR}/granseg-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/granseg-config.cmake
              ${PROJECT_BINARY_DIR}/granseg-config-version.cmake
        DESTINATION ${GS_CMAKE_DIR})

# pkg-config: the prefix is found from the .pc file's own place, so the
# file stays right under `cmake --install build --prefix P` for any P
set(GS_PC_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(IS_ABSOLUTE "${GS_PC_DIR}")
  set(GS_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH GS_PC_UP "/gs_prefix/${GS_PC_DIR}" "/gs_prefix")
  string(REGEX REPLACE "/$" "" GS_PC_UP "${GS_PC_UP}")
  set(GS_PC_PREFIX "\${pcfiledir}/${GS_PC_UP}")
endif()
set(GS_PC_LIBS_PRIVATE "-lklu -lumfpack -larpack -lm")
if(OpenMP_C_FOUND)
  string(APPEND GS_PC_LIBS_PRIVATE " ${OpenMP_C_FLAGS}")
endif()
configure_file(cmake/granseg.pc.in ${PROJECT_BINARY_DIR}/granseg.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/granseg.pc DESTINATION ${GS_PC_DIR})

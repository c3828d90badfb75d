# Install rules and the CMake package: `cmake --install build --prefix P` puts spa-cli in P/bin,
# the libraries in P/lib, their headers in P/include/spa/<folder>/ (so that an installed
# consumer writes the same #include "core/types.hpp" as the tree), the Python package and
# P/lib/cmake/spa/ (spaConfig.cmake, its version file and the exported targets spa::core,
# spa::nn, ...), which find_package(spa) reads (docs/architecture.md, "Using spa-marl as a library").
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(SPA_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/spa)
set(SPA_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/spa)

# spa_export_library(target export_name include_root): the target's include root (a folder of
# the tree here, include/spa once installed), installed and exported as spa::<export_name>,
# with the headers of the calling folder under include/spa/<folder>. Every header of a
# library's folder is installed, not a list: a public header includes its neighbours, and a
# list kept by hand would miss the next one.
function(spa_export_library target export_name include_root)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${include_root}>
                                              $<INSTALL_INTERFACE:${SPA_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  install(TARGETS ${target} EXPORT spaTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
  install(FILES ${headers} DESTINATION ${SPA_INSTALL_INCLUDEDIR}/${folder})
endfunction()

# the package files; called once every exported target exists
function(spa_install_package)
  install(EXPORT spaTargets NAMESPACE spa:: FILE spaTargets.cmake DESTINATION ${SPA_INSTALL_CMAKEDIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/spaConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/spaConfig.cmake
                                INSTALL_DESTINATION ${SPA_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/spaConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/spaConfig.cmake ${PROJECT_BINARY_DIR}/spaConfigVersion.cmake
          DESTINATION ${SPA_INSTALL_CMAKEDIR})
endfunction()

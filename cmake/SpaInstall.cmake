# Install rules and the CMake package: `cmake --install build --prefix P` puts spa-cli in P/bin,
# the libraries in P/lib, their headers in P/include/spa/<folder>/ (included as
# <spa/core/types.hpp>, in the tree as outside it), the Python package and P/lib/cmake/spa/
# (spaConfig.cmake, its version file and the exported targets spa::core, spa::nn, ...), which
# find_package(spa) reads (docs/architecture.md, "Using spa-marl as a library").
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(SPA_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/spa)
set(SPA_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/spa)
# the build tree's include root: include/spa/<folder> links to each library's source folder, so
# that the tree includes its headers by the names an installed consumer does
set(SPA_BUILD_INCLUDEDIR ${PROJECT_BINARY_DIR}/include)

# spa_header_folder(folder source_dir): <build>/include/spa/<folder> -> source_dir.
function(spa_header_folder folder source_dir)
  file(MAKE_DIRECTORY ${SPA_BUILD_INCLUDEDIR}/spa)
  if(NOT EXISTS ${SPA_BUILD_INCLUDEDIR}/spa/${folder})
    file(CREATE_LINK ${source_dir} ${SPA_BUILD_INCLUDEDIR}/spa/${folder} SYMBOLIC)
  endif()
endfunction()

# spa_export_library(target export_name): the target's headers (the calling folder's) included as
# <spa/<folder>/x.hpp> here and once installed, installed and exported as spa::<export_name>.
# Every header of a library's folder is installed, not a list: a public header includes its
# neighbours, and a list kept by hand would miss the next one.
function(spa_export_library target export_name)
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  spa_header_folder(${folder} ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${SPA_BUILD_INCLUDEDIR}>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  install(TARGETS ${target} EXPORT spaTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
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

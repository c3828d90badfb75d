# The Debian package spa-marl_<version>_amd64.deb (scripts/package.sh; docs/architecture.md,
# "Using spa-marl as a library"): spa-cli, the headers, libraries and CMake package, and the
# Python package, under /usr. Its dependencies are the Debian packages the build uses: the
# -dev packages, since find_package(spa) finds them again in a consumer's build, and what
# dpkg-shlibdeps reads off spa-cli and the Python module (libtorch1.13, libspdlog1.1, ...).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME spa-marl)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "spa-marl")
set(CPACK_PACKAGE_CONTACT "spa-marl developers <spa-marl@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "SPA-MARL: sub-optimal policy aided multi-agent RL for flocking control (C++, LibTorch)")
set(CPACK_PACKAGE_DESCRIPTION
    "spa-cli trains and evaluates SPA-MARL, MADDPG, MATD3, their ablations and behaviour cloning on a 2-D flocking task and MPE's simple_spread; the C++ libraries, headers and CMake package (find_package(spa)) build new environments on it; the Python package spa_marl exposes the environments in PettingZoo's and Gymnasium's conventions.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(spa_deb_depends "libeigen3-dev (>= 3.4), nlohmann-json3-dev (>= 3.10), libspdlog-dev (>= 1.10), libcli11-dev (>= 2.1), libopenblas0-openmp")
if(SPA_HAVE_TORCH)
  string(APPEND spa_deb_depends ", libtorch-dev")
endif()
if(SPA_HAVE_PYTHON)
  string(APPEND spa_deb_depends ", python3 (>= 3.9), python3-numpy")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${spa_deb_depends}")
include(CPack)

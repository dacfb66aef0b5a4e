# `cpack -G DEB` (docs/install.md): one .deb of what cmake --install installs, under
# /usr, its dependencies Debian package names: the shared libraries' packages from dpkg-shlibdeps,
# and the Python packages the module imports.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME pipeflow)
set(CPACK_PACKAGE_VENDOR "pipeflow")
set(CPACK_PACKAGE_CONTACT "pipeflow developers <pipeflow@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "DEM simulations and campaigns of granular flow in textured pipes")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-numpy, python3-pandas, fonts-dejavu-core")
# The headers' own dependencies, for find_package(pipeflow) users.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libeigen3-dev, nlohmann-json3-dev, libtbb-dev, libsqlite3-dev, python3-matplotlib, paraview")
include(CPack)

# `cmake --install` (docs/install.md): the binary, the engine and results libraries with
# their headers, the CMake package (find_package(pipeflow) gives pipeflow::engine and
# pipeflow::db), the Python module and the docs, at the GNU install directories.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS pipeflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The libraries keep their folder-relative includes ("engine/scene.hpp") under include/pipeflow/.
set(PIPEFLOW_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/pipeflow)
foreach(lib engine db)
  target_include_directories(pipeflow_${lib} INTERFACE $<INSTALL_INTERFACE:${PIPEFLOW_INSTALL_INCLUDEDIR}>)
  set_target_properties(pipeflow_${lib} PROPERTIES EXPORT_NAME ${lib})
  install(DIRECTORY ${lib}/ DESTINATION ${PIPEFLOW_INSTALL_INCLUDEDIR}/${lib} FILES_MATCHING PATTERN "*.hpp")
endforeach()
# pipeflow_warnings is only a private link of the static libraries, but an export has to name it.
set_target_properties(pipeflow_warnings PROPERTIES EXPORT_NAME warnings)
install(TARGETS pipeflow_engine pipeflow_db pipeflow_warnings EXPORT pipeflowTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(PIPEFLOW_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pipeflow)
install(EXPORT pipeflowTargets NAMESPACE pipeflow:: DESTINATION ${PIPEFLOW_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/pipeflowConfig.cmake.in
  ${PROJECT_BINARY_DIR}/pipeflowConfig.cmake INSTALL_DESTINATION ${PIPEFLOW_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pipeflowConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pipeflowConfig.cmake ${PROJECT_BINARY_DIR}/pipeflowConfigVersion.cmake
        DESTINATION ${PIPEFLOW_CMAKE_DIR})

# The Python package where Debian's python3 looks (relative to the prefix: /usr gives
# /usr/lib/python3/dist-packages).
set(PIPEFLOW_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where the Python package pipeflow is installed (relative to the prefix)")
if(TARGET _pipeflow)
  install(TARGETS _pipeflow LIBRARY DESTINATION ${PIPEFLOW_PYTHON_INSTALL_DIR}/pipeflow)
  install(FILES ${PROJECT_SOURCE_DIR}/python/pipeflow/__init__.py DESTINATION ${PIPEFLOW_PYTHON_INSTALL_DIR}/pipeflow)
endif()

install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(DIRECTORY campaigns DESTINATION ${CMAKE_INSTALL_DATADIR}/pipeflow)

# The Python module `pipeflow` (docs/python.md): the extension _pipeflow (pybind11, Debian
# pybind11-dev) over pipeflow_sweep, and the pure-Python package around it. The package is laid
# out in the build tree as it is installed (build/python/pipeflow/), so that the tests import
# exactly what is installed: PYTHONPATH=build/python.
pybind11_add_module(_pipeflow module.cpp)
target_include_directories(_pipeflow PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_pipeflow PRIVATE pipeflow_sweep pipeflow_version pipeflow_warnings)
set(PIPEFLOW_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(_pipeflow PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PIPEFLOW_PYTHON_DIR}/pipeflow)
configure_file(pipeflow/__init__.py ${PIPEFLOW_PYTHON_DIR}/pipeflow/__init__.py COPYONLY)

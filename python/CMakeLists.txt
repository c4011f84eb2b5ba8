# The Python package `synergy` (docs/python.md): the compiled module synergy._synergy (pybind11)
# and the pure-Python layer beside it (pandas tables, study dictionaries). The build tree's
# ${CMAKE_BINARY_DIR}/python is an importable folder (PYTHONPATH=build/python); `cmake --install`
# puts the package under SYNERGY_PYTHON_INSTALL_DIR.
# Debian's interpreter, whose numpy, pandas and pytest come from python3-* packages; another one
# (a pyenv or conda shim first on PATH) is used only when named with -DPython3_EXECUTABLE=.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(SYNERGY_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "The interpreter the module is built for")
# pybind11 looks for the interpreter itself: hand it the same one.
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

include(GNUInstallDirs)
set(SYNERGY_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/site-packages" CACHE STRING
    "Where cmake --install puts the Python package, relative to the prefix (never a dpkg-managed folder)")
# Debian's own python3 folders belong to dpkg: refuse them, whatever the prefix.
set(_python_dest "${SYNERGY_PYTHON_INSTALL_DIR}")
if(NOT IS_ABSOLUTE "${_python_dest}")
  set(_python_dest "${CMAKE_INSTALL_PREFIX}/${_python_dest}")
endif()
if(_python_dest MATCHES "^/usr/lib/python3[.0-9]*/dist-packages")
  message(FATAL_ERROR "SYNERGY_PYTHON_INSTALL_DIR: ${_python_dest} is a dpkg-managed folder; "
                      "choose another prefix or -DSYNERGY_PYTHON_INSTALL_DIR=…")
endif()

set(package_dir ${CMAKE_BINARY_DIR}/python/synergy)
pybind11_add_module(_synergy MODULE
  src/module.cpp
  src/bind_core.cpp
  src/bind_study.cpp)
target_include_directories(_synergy PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(_synergy PRIVATE core io archive prep search study)
set_target_properties(_synergy PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
synergy_target_warnings(_synergy)
# pybind11's headers trip -Wshadow and -Wconversion in the project's warning set.
target_compile_options(_synergy PRIVATE -Wno-shadow -Wno-conversion -Wno-old-style-cast)

# The pure-Python files are copied beside the module at build time.
set(py_files __init__.py _tables.py _synergy.pyi py.typed)
set(copied)
foreach(f ${py_files})
  add_custom_command(OUTPUT ${package_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/synergy/${f} ${package_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/synergy/${f})
  list(APPEND copied ${package_dir}/${f})
endforeach()
add_custom_target(synergy_python ALL DEPENDS ${copied} _synergy)

install(TARGETS _synergy LIBRARY DESTINATION ${SYNERGY_PYTHON_INSTALL_DIR}/synergy COMPONENT python)
foreach(f ${py_files})
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/synergy/${f} DESTINATION ${SYNERGY_PYTHON_INSTALL_DIR}/synergy
          COMPONENT python)
endforeach()

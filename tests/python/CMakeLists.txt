# The Python package's tests (pytest, Debian python3-pytest), one CTest entry per file so they
# run in parallel, against the build tree's package (build/python) and CLI; and the type stubs
# checked against the compiled module with mypy's stubtest (Debian mypy). scripts/check_pip.sh runs
# the same files against the package pip installed.
set(env
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  "SYNERGY_BINARY=$<TARGET_FILE:synergy>"
  "SYNERGY_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "SYNERGY_MOCAP_DIR=${SYNERGY_MOCAP_DIR}"
  "MPLBACKEND=Agg")
foreach(name capture fit study tables python_model docs errors arguments fuzz_api)
  add_test(NAME python.${name}
           COMMAND ${SYNERGY_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${env}" LABELS python TIMEOUT 600)
endforeach()
add_test(NAME python.stubtest
         COMMAND ${SYNERGY_PYTHON_EXECUTABLE} -m mypy.stubtest synergy._synergy --ignore-missing-stub
                 --allowlist ${CMAKE_CURRENT_SOURCE_DIR}/stubtest_allowlist.txt)
set_tests_properties(python.stubtest PROPERTIES ENVIRONMENT "${env}" LABELS python TIMEOUT 300)
add_test(NAME python.mypy
         COMMAND ${SYNERGY_PYTHON_EXECUTABLE} -m mypy --no-error-summary --ignore-missing-imports
                 ${CMAKE_BINARY_DIR}/python/synergy ${CMAKE_CURRENT_SOURCE_DIR}/mypy_example.py)
set_tests_properties(python.mypy PROPERTIES ENVIRONMENT "${env}" LABELS python TIMEOUT 300
                     WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/python)

# Tests of the synergy command line, run as a user would run it.
synergy_add_test(synergy_cli_tests
  LABELS cli
  SOURCES
    cli_test.cpp
    sweep_cli_test.cpp
    archive_cli_test.cpp
    fit_cli_test.cpp
    errors_cli_test.cpp
    arguments_cli_test.cpp
    outputs_cli_test.cpp
    plugin_cli_test.cpp
    data_cli_test.cpp
  LIBS core io archive prep nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(synergy_cli_tests PRIVATE SYNERGY_EXE="$<TARGET_FILE:synergy>")
add_dependencies(synergy_cli_tests synergy)

# Plug-ins (plugin_cli_test.cpp): examples/downstream's model and searcher built as the tool's
# plug-in, on synergy::plugin alone as an installed one is, and the libraries it must refuse.
add_library(synergy_test_plugin MODULE ${PROJECT_SOURCE_DIR}/examples/downstream/plugin.cpp
                                       ${PROJECT_SOURCE_DIR}/examples/downstream/downstream_models.cpp)
target_link_libraries(synergy_test_plugin PRIVATE synergy::plugin)
synergy_target_warnings(synergy_test_plugin)
foreach(_bad 1 2 3)
  add_library(synergy_bad_plugin${_bad} MODULE bad_plugin.cpp)
  target_compile_definitions(synergy_bad_plugin${_bad} PRIVATE BAD_PLUGIN=${_bad})
  target_link_libraries(synergy_bad_plugin${_bad} PRIVATE synergy::plugin)
  synergy_target_warnings(synergy_bad_plugin${_bad})
endforeach()
target_compile_definitions(synergy_cli_tests PRIVATE
  SYNERGY_TEST_PLUGIN="$<TARGET_FILE:synergy_test_plugin>"
  SYNERGY_BAD_PLUGIN_NOT_PLUGIN="$<TARGET_FILE:synergy_bad_plugin1>"
  SYNERGY_BAD_PLUGIN_ABI="$<TARGET_FILE:synergy_bad_plugin2>"
  SYNERGY_BAD_PLUGIN_NO_ENTRY="$<TARGET_FILE:synergy_bad_plugin3>")
add_dependencies(synergy_cli_tests synergy_test_plugin synergy_bad_plugin1 synergy_bad_plugin2 synergy_bad_plugin3)

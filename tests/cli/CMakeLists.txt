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
    data_cli_test.cpp
  LIBS core io archive prep nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(synergy_cli_tests PRIVATE SYNERGY_EXE="$<TARGET_FILE:synergy>")
add_dependencies(synergy_cli_tests synergy)

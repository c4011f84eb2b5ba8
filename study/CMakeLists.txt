# study: study files and their resolution into training groups, the sweep runner, generalisation
# studies, reports, replay and the browser viewer's page. Between search/io/prep and the command-line tool.
synergy_library(study
  SOURCES
    axes.cpp
    config.cpp
    sources.cpp
    fingerprint.cpp
    sweep.cpp
    runner.cpp
    fit.cpp
    schedule.cpp
    generalise.cpp
    report.cpp
    stats.cpp
    bounds.cpp
    recovery.cpp
    replay.cpp
    view.cpp
  PUBLIC_LIBS core io archive prep search
  # Study files are TOML (toml++); reports as JSON through nlohmann-json.
  PRIVATE_LIBS tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

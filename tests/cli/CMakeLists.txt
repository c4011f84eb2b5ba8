# Tests of cli/ (see tests/CMakeLists.txt for synergy_add_test).

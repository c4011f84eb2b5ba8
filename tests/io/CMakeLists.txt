# Tests of io/ (see tests/CMakeLists.txt for synergy_add_test).

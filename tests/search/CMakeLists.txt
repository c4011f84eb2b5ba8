# Tests of search/ (see tests/CMakeLists.txt for synergy_add_test).

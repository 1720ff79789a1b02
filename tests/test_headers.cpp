// The source of the tests' precompiled headers (archi_test_headers in tests/CMakeLists.txt):
// compiling it builds them; it defines nothing.

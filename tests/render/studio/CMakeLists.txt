# Studio GL tests; sources are added to swan_render_gl_tests (defined in tests/render/CMakeLists.txt).

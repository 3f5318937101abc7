# The OpenGL 3.3 core loader is generated at build time by Debian's python3-glad (2.x) from the
# Khronos XML it ships (--reproducible: nothing is fetched). --mx gives one function table per
# context instead of global function pointers, so OSMesa, EGL and a host context can coexist in
# one process. libGL is never linked: entry points come from the provider's GetProcAddress.
find_program(SWAN_GLAD_EXECUTABLE glad REQUIRED
             DOC "glad 2 loader generator (Debian package python3-glad)")
set(_glad_dir ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${_glad_dir}/include/glad/gl.h ${_glad_dir}/include/KHR/khrplatform.h
         ${_glad_dir}/src/gl.c
  COMMAND ${SWAN_GLAD_EXECUTABLE} --quiet --reproducible --api gl:core=3.3 --extensions=
          --out-path ${_glad_dir} c --mx
  COMMENT "Generating the OpenGL 3.3 core loader with glad"
  VERBATIM)
add_library(swan_glad STATIC ${_glad_dir}/src/gl.c)
target_include_directories(swan_glad SYSTEM PUBLIC ${_glad_dir}/include)
set_target_properties(swan_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)

target_sources(swan_render PRIVATE
  egl_platform.cc
  framebuffer.cc
  gl_context.cc
  gl_objects.cc
  osmesa_platform.cc)
target_link_libraries(swan_render PUBLIC swan_glad PRIVATE ${CMAKE_DL_LIBS})

# Writes OUT: the shader sources VERT and FRAG as C++ raw string literals.
file(READ ${VERT} vert)
file(READ ${FRAG} frag)
file(WRITE ${OUT} "// Generated from render/gl/shaders/ by embed_shaders.cmake; do not edit.\n#pragma once\n"
  "namespace vrg {\ninline constexpr const char* kSceneVertexShader = R\"GLSL(${vert})GLSL\";\n"
  "inline constexpr const char* kSceneFragmentShader = R\"GLSL(${frag})GLSL\";\n}  // namespace vrg\n")

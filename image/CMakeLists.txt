# vrg_image: image files every stage writes (8-bit PNG, written atomically) and text labels on
# them. libpng and stb stay private.
vrg_add_library(vrg_image SOURCES png.cc text.cc PUBLIC vrg_core PRIVATE PNG::PNG PkgConfig::STB)

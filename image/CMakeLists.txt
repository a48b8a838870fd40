# vrg_image: image files every stage writes (8- and 16-bit PNG, written atomically), text labels,
# lines and rectangles on them. libpng and stb stay private.
vrg_add_library(vrg_image SOURCES draw.cc png.cc text.cc PUBLIC vrg_core PRIVATE PNG::PNG PkgConfig::STB)

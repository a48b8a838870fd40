# vrg_image: image files every stage writes (8-bit PNG, written atomically). libpng stays private.
vrg_add_library(vrg_image SOURCES png.cc PUBLIC vrg_core PRIVATE PNG::PNG)

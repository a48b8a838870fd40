# vrg_gl_osmesa: the offscreen OSMesa context and the GL backend on it for `render --backend gl`.
vrg_add_library(vrg_gl_osmesa SOURCES osmesa_context.cc PUBLIC vrg_render_gl
                PRIVATE PkgConfig::OSMESA)

# vrg_gl_window: a GLFW window whose OpenGL context the GL renderer draws into (the viewer), on
# libGL (glvnd); never in the same executable as vrg_gl_osmesa.
vrg_add_library(vrg_gl_window SOURCES glfw_context.cc PUBLIC vrg_render_gl
                PRIVATE glfw OpenGL::GL)

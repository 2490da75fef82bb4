# The framebuffer sink is libc only (a board's screen without OpenCV); the others live in arkin::hal_opencv.
arkin_module(hal_framebuffer SOURCES framebuffer_sink.cpp DEPS arkin::base)

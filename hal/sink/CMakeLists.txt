# The core sinks are libc only (none, the framebuffer of a board's screen, PNG through the small writer, frame
# hashes); MP4, OpenCV PNG and windows live in arkin::hal_opencv (host), and the firmware build's open_sink() in
# arkin::hal_sinks_firmware.
arkin_module(hal_framebuffer SOURCES framebuffer_sink.cpp core_sinks.cpp png_writer.cpp DEPS arkin::base)
arkin_module(hal_sinks_firmware SOURCES firmware_sinks.cpp DEPS arkin::hal_framebuffer)

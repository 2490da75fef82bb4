# Camera frames and sinks (the capture and sink threads' I/O).
arkin_test(camera_frame_test SOURCES camera_frame_test.cpp framebuffer_sink_test.cpp
           DEPS arkin::hal_camera_frame arkin::hal_framebuffer LABELS core)
if(ARKIN_WITH_OPENCV)
  arkin_test(opencv_camera_sink_test SOURCES opencv_camera_sink_test.cpp DEPS arkin::hal_opencv)
endif()
# The firmware build's camera conversions and PNG / hash sinks (libc only; the PNG also read back by OpenCV on the host).
arkin_test(core_io_test SOURCES pixel_formats_test.cpp png_writer_test.cpp DEPS arkin::hal_v4l2 arkin::hal_framebuffer
           LABELS core)
if(ARKIN_WITH_OPENCV)
  target_link_libraries(core_io_test PRIVATE arkin::hal_opencv)
  target_compile_definitions(core_io_test PRIVATE ARKIN_TEST_WITH_OPENCV=1)
endif()

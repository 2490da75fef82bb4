# Camera frames and sinks (the capture and sink threads' I/O).
arkin_test(camera_frame_test SOURCES camera_frame_test.cpp framebuffer_sink_test.cpp
           DEPS arkin::hal_camera_frame arkin::hal_framebuffer LABELS core)
if(ARKIN_WITH_OPENCV)
  arkin_test(opencv_camera_sink_test SOURCES opencv_camera_sink_test.cpp DEPS arkin::hal_opencv)
endif()

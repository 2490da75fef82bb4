# Frame storage is part of the realtime core; OpenCV sources are host side (arkin::hal_opencv).
arkin_module(hal_camera_frame SOURCES camera_frame.cpp DEPS arkin::base)
# V4L2 capture without OpenCV (mmap streaming, GREY / YUYV): the firmware build's camera; libc + Linux headers.
arkin_module(hal_v4l2 SOURCES pixel_formats.cpp v4l2_camera.cpp DEPS arkin::hal_camera_frame)
if(NOT ARKIN_WITH_OPENCV)
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui)
arkin_module(hal_opencv
  SOURCES opencv_camera.cpp image_file.cpp ../sink/frame_sinks.cpp
  DEPS arkin::hal_camera_frame arkin::hal_framebuffer ${OpenCV_LIBS})

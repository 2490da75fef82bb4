// Image files read through OpenCV, with messages that name the file: a folder, a missing file, a file OpenCV cannot
// decode and one whose header claims more pixels than OpenCV reads (CV_IO_MAX_IMAGE_PIXELS, where imread throws
// its raw assertion text). Host side, start-up / tool work.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace arkin::hal {

// `flags` as cv::imread's. An empty Mat and `problem` ("path: reason") when the file cannot be used.
cv::Mat read_image(const std::string& path, int flags, std::string& problem);

}  // namespace arkin::hal

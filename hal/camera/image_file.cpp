#include "hal/camera/image_file.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <system_error>

namespace arkin::hal {

cv::Mat read_image(const std::string& path, int flags, std::string& problem) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    problem = path + ": is a folder, expected an image file";
    return {};
  }
  if (!std::filesystem::exists(path, ec)) {
    problem = path + ": no such file";
    return {};
  }
  try {
    cv::Mat image = cv::imread(path, flags);
    if (image.empty()) problem = path + ": not an image OpenCV can read (PNG, JPEG, BMP, TIFF, PPM ...)";
    return image;
  } catch (const cv::Exception& e) {
    const std::string what = e.what();
    problem = what.find("CV_IO_MAX_IMAGE_PIXELS") != std::string::npos
                  ? path +
                        ": the image is larger than OpenCV reads (its header claims more than 2^30 pixels; "
                        "a broken or hostile file?)"
                  : path + ": cannot read image (" + e.err + ")";
    return {};
  }
}

}  // namespace arkin::hal

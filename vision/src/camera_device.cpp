// See camera_device.hpp.
#include <armtrack/vision/camera_device.hpp>

#include <sys/stat.h>
#include <unistd.h>

namespace armtrack::vision {

std::string camera_problem(const std::string& device) {
  struct stat st {};
  if (::stat(device.c_str(), &st) != 0)
    return "there is no camera at " + device + " (is it plugged in? `ls /dev/video*` lists the cameras)";
  if (!S_ISCHR(st.st_mode))
    return device + " is not a camera device (expected a /dev/videoN character device)";
  if (::access(device.c_str(), R_OK | W_OK) != 0)
    return "no permission to open " + device + " (add yourself to the 'video' group, then log in again)";
  return {};
}

std::string camera_open_failure(const std::string& device) {
  if (auto p = camera_problem(device); !p.empty()) return p;
  return device +
         " cannot be used as a camera (is another program using it? is it a capture device? "
         "`v4l2-ctl --list-devices` tells)";
}

}  // namespace armtrack::vision

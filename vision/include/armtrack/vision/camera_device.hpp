#pragma once
// What is wrong with a camera device path, in words a patient or carer can act on: shared by
// `armtrack demo` (checked before anything starts) and the vision node (when it cannot open or
// reopen the camera).
#include <string>

namespace armtrack::vision {

/// Empty when `device` is a character device this user may open; else what is wrong and what to do.
std::string camera_problem(const std::string& device);

/// The node's status when OpenCV cannot open `device`: camera_problem(device), or, when the device
/// itself looks fine, that it cannot be used as a camera (in use by another program, or not a
/// capture device).
std::string camera_open_failure(const std::string& device);

}  // namespace armtrack::vision

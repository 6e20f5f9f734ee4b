#include "preview.hpp"

#include <opencv2/highgui.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace armtrack::vision_node {

Preview::Preview(bool wanted) {
  if (!wanted) return;
  if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
    std::fprintf(stderr,
                 "vision-node: --preview: there is no display here (DISPLAY is not set), so no "
                 "window; tracking goes on without it\n");
    return;
  }
  // OpenCV's window toolkit (Qt on Debian) aborts the process when the display cannot be used:
  // try it in a child first.
  if (!window_opens()) {
    std::fprintf(stderr,
                 "vision-node: --preview: cannot open a window on display '%s', so no window; "
                 "tracking goes on without it\n",
                 std::getenv("DISPLAY") ? std::getenv("DISPLAY") : std::getenv("WAYLAND_DISPLAY"));
    return;
  }
  cv::namedWindow(kWindow, cv::WINDOW_AUTOSIZE);
  on_ = true;
}

Preview::~Preview() {
  if (on_) cv::destroyWindow(kWindow);
}

void Preview::show(const cv::Mat& bgr, const vision::BandDetection& d, double fps,
                   const std::vector<vision::ColourRegion>& lookalikes,
                   const std::optional<vision::ImageGate>& gate) {
  if (!on_) return;
  bgr.copyTo(canvas_);
  char status[64];
  std::snprintf(status, sizeof status, "%.0f frames/s", fps);
  if (gate) vision::draw_gate(canvas_, *gate);
  vision::draw_lookalikes(canvas_, lookalikes);
  vision::draw_detection(canvas_, d, status);
  cv::imshow(kWindow, canvas_);
  if (cv::waitKey(1) == 27) {  // Esc: close the preview, keep tracking
    cv::destroyWindow(kWindow);
    on_ = false;
  }
}

bool Preview::window_opens() {
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, STDOUT_FILENO);
      ::dup2(null, STDERR_FILENO);
    }
    try {
      cv::namedWindow("armtrack display probe", cv::WINDOW_AUTOSIZE);
      cv::destroyAllWindows();
      ::_exit(0);
    } catch (...) {
      ::_exit(1);
    }
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace armtrack::vision_node

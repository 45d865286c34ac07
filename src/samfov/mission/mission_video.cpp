#include "samfov/mission/mission_video.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "samfov/core/error.hpp"

namespace samfov::mission {

struct MissionVideo::Impl {
  cv::VideoWriter writer;
  std::string path;
  double fps = 15.0;
  int panel_height = 480;
  int frames = 0;
  cv::Size size;
};

MissionVideo::MissionVideo(const std::string& path, double fps, int panel_height)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->fps = fps;
  impl_->panel_height = panel_height;
}

MissionVideo::~MissionVideo() { close(); }

namespace {

void polyline(cv::Mat& image, const std::vector<Eigen::Vector2d>& points, double scale,
              const cv::Scalar& colour, int thickness) {
  if (points.size() < 2) return;
  std::vector<cv::Point> pts;
  for (const Eigen::Vector2d& p : points) {
    pts.emplace_back(static_cast<int>(std::lround(p.x() * scale)),
                     static_cast<int>(std::lround(p.y() * scale)));
  }
  cv::polylines(image, pts, true, colour, thickness, cv::LINE_AA);
}

}  // namespace

void MissionVideo::add(const std::vector<VideoPanel>& panels,
                       const std::vector<std::string>& caption) {
  const int h = impl_->panel_height;
  std::vector<cv::Mat> scaled;
  for (const VideoPanel& panel : panels) {
    cv::Mat out;
    if (panel.rgb == nullptr || panel.width <= 0 || panel.height <= 0) {
      out = cv::Mat(h, h * 4 / 3, CV_8UC3, cv::Scalar(40, 40, 40));
    } else {
      const cv::Mat rgb(panel.height, panel.width, CV_8UC3,
                        const_cast<std::uint8_t*>(panel.rgb->data()));
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      const double scale = static_cast<double>(h) / panel.height;
      cv::resize(bgr, out, cv::Size(static_cast<int>(std::lround(panel.width * scale)), h), 0, 0,
                 cv::INTER_AREA);
      for (const auto& quad : panel.tag_quads) {
        polyline(out, {quad.begin(), quad.end()}, scale, cv::Scalar(0, 220, 0), 2);
      }
      polyline(out, panel.hole_detection, scale, cv::Scalar(0, 220, 255), 2);
      polyline(out, panel.hole_estimate, scale, cv::Scalar(255, 0, 255), 1);
    }
    cv::putText(out, panel.title, cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
    scaled.push_back(out);
  }
  cv::Mat row;
  cv::hconcat(scaled, row);
  const int bar = 26 * static_cast<int>(std::max<std::size_t>(1, caption.size())) + 8;
  cv::Mat frame(row.rows + bar, row.cols, CV_8UC3, cv::Scalar(25, 25, 25));
  row.copyTo(frame(cv::Rect(0, 0, row.cols, row.rows)));
  for (std::size_t i = 0; i < caption.size(); ++i) {
    cv::putText(frame, caption[i], cv::Point(10, row.rows + 24 + 26 * static_cast<int>(i)),
                cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  }
  if (!impl_->writer.isOpened()) {
    impl_->size = frame.size();
    if (!impl_->writer.open(impl_->path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), impl_->fps,
                            impl_->size, true)) {
      throw Error(impl_->path, "OpenCV's VideoWriter cannot open the video file (mp4v)");
    }
  }
  if (frame.size() != impl_->size) cv::resize(frame, frame, impl_->size);
  impl_->writer.write(frame);
  ++impl_->frames;
}

void MissionVideo::close() {
  if (impl_ && impl_->writer.isOpened()) impl_->writer.release();
}

int MissionVideo::frames() const { return impl_->frames; }

}  // namespace samfov::mission

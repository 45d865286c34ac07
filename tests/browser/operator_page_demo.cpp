// A stand-in for `samfov teleop` behind the operator page, for the browser test
// (operator_page.py) and for looking at the page without a simulation: an OperatorServer with
// synthetic moving JPEGs for cam0 and cam1 (640x480, 15 Hz), a state JSON of the teleop loop's
// schema (10 Hz), and every webInput() reading written to a CSV at 100 Hz.
//
//   operator_page_demo [--port N] [--duration S] [--csv FILE]
//
// Prints "listening on http://127.0.0.1:<port>/" once serving; ends after S seconds or on
// SIGINT/SIGTERM. CSV columns: wall_s (Unix time), t_s (since start), connected, age_s (t_s -
// last_event_s), the axes and buttons by name (kAxisNames, kButtonNames).
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

#include "samfov/core/error.hpp"
#include "samfov/operator_web/operator_server.hpp"

namespace {

using samfov::teleop::InputReading;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// A frame that visibly moves: a grid scrolling with t, a disc on a circle, the camera's name
// and the frame count.
std::vector<std::uint8_t> syntheticJpeg(int camera, long frame, double t) {
  cv::Mat img(480, 640, CV_8UC3, camera == 0 ? cv::Scalar(60, 45, 30) : cv::Scalar(30, 50, 40));
  const int shift = static_cast<int>(t * 40.0) % 40;
  for (int x = shift; x < img.cols; x += 40) {
    cv::line(img, {x, 0}, {x, img.rows - 1}, cv::Scalar(90, 90, 90), 1);
  }
  for (int y = shift; y < img.rows; y += 40) {
    cv::line(img, {0, y}, {img.cols - 1, y}, cv::Scalar(90, 90, 90), 1);
  }
  const double phase = t * (camera == 0 ? 1.3 : -0.9);
  const cv::Point centre(320 + static_cast<int>(180 * std::cos(phase)),
                         240 + static_cast<int>(140 * std::sin(phase)));
  cv::circle(img, centre, 36, camera == 0 ? cv::Scalar(40, 160, 255) : cv::Scalar(255, 170, 60),
             cv::FILLED, cv::LINE_AA);
  cv::putText(img,
              (camera == 0 ? "cam0 demo  frame " : "cam1 demo  frame ") + std::to_string(frame),
              {16, 36}, cv::FONT_HERSHEY_SIMPLEX, 0.9, cv::Scalar(235, 235, 235), 2, cv::LINE_AA);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
  return jpeg;
}

int run(int argc, char** argv) {
  int port = 0;
  double duration = 30.0;
  std::string csv_path = "operator_page_demo.csv";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) throw samfov::Error("operator_page_demo", "missing value after " + a);
    const std::string v = argv[++i];
    if (a == "--port") {
      port = std::stoi(v);
    } else if (a == "--duration") {
      duration = std::stod(v);
    } else if (a == "--csv") {
      csv_path = v;
    } else {
      throw samfov::Error("operator_page_demo", "unknown option " + a);
    }
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  samfov::teleop::OperatorServerOptions options;
  options.port = port;
  samfov::teleop::OperatorServer server(options);
  server.start();
  std::cout << "listening on http://127.0.0.1:" << server.port() << "/" << std::endl;

  std::ofstream csv(csv_path);
  if (!csv) throw samfov::Error(csv_path, "cannot write");
  csv << "wall_s,t_s,connected,age_s";
  for (const char* name : samfov::teleop::kAxisNames) csv << ',' << name;
  for (const char* name : samfov::teleop::kButtonNames) csv << ',' << name;
  csv << '\n';

  const auto t0 = Clock::now();
  auto since = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };

  std::thread cameras([&] {
    long frame = 0;
    auto next = Clock::now();
    while (!g_stop) {
      const double t = since();
      server.publishFrame(0, syntheticJpeg(0, frame, t));
      server.publishFrame(1, syntheticJpeg(1, frame, t));
      ++frame;
      next += std::chrono::microseconds(1000000 / 15);
      std::this_thread::sleep_until(next);
    }
  });

  // The "loop": 100 Hz reads; a toy tool that moves with the left stick while the deadman is
  // held, and a yaw that follows a slow target, so that the page has something to show.
  double ee[3] = {0.6, 0.0, 0.9};
  double yaw = 0.0;
  nlohmann::json timeline = nlohmann::json::array();
  auto next = Clock::now();
  for (long tick = 0; !g_stop; ++tick) {
    const double t = since();
    if (t >= duration) break;
    const InputReading r = server.webInput().read(t);
    const double age = r.connected ? t - r.last_event_s : -1.0;
    csv << std::fixed;
    csv.precision(4);
    csv << wallSeconds() << ',' << t << ',' << (r.connected ? 1 : 0) << ',' << age;
    for (double a : r.input.axes) csv << ',' << a;
    for (bool b : r.input.buttons) csv << ',' << (b ? 1 : 0);
    csv << '\n';
    csv.flush();

    const std::string status = !r.connected ? "lost" : age > 0.5 ? "stale" : "ok";
    const bool deadman = status == "ok" && r.input.buttons[samfov::teleop::kDeadman];
    const double v = 0.1;  // m/s at full stick
    double speed = 0.0;
    if (deadman) {
      ee[0] += 0.01 * v * r.input.axes[samfov::teleop::kLeftX];
      ee[2] += 0.01 * v * r.input.axes[samfov::teleop::kLeftY];
      speed = v * std::hypot(r.input.axes[samfov::teleop::kLeftX],
                             r.input.axes[samfov::teleop::kLeftY]);
    }
    const double target = 20.0 * std::sin(0.2 * t);
    yaw += 0.01 * 2.0 * (target - yaw);
    if (tick % 10 == 0) {
      timeline.push_back({t, yaw, target});
      if (timeline.size() > 200) timeline.erase(timeline.begin());
      nlohmann::json s = {
          {"t", t},
          {"realtime", true},
          {"mission_state", "teleop"},
          {"control", "operator"},
          {"yaw_source", "fov"},
          {"twist_frame", "camera"},
          {"input", {{"source", "web page (demo)"}, {"status", status}, {"deadman", deadman}}},
          {"robot",
           {{"yaw_deg", yaw},
            {"yaw_target_deg", target},
            {"ee_m", {ee[0], ee[1], ee[2]}},
            {"ee_speed_m_s", speed},
            {"depth_mm", 0.0},
            {"contact_N", 0.0}}},
          {"fov",
           {{"enabled", true},
            {"score", 0.8 + 0.1 * std::sin(t)},
            {"visible", 5},
            {"terms", {{"tags", 0.9}, {"hole", 0.7}, {"occlusion", 0.05}}}}},
          {"perception",
           {{"box_tracked", true},
            {"hole_tracked", true},
            {"cam0_tags", 5},
            {"cam0_hole", true},
            {"cam1_hole", false}}},
          {"timing", {{"worst_control_period_ms", 1.02}, {"late_periods", 0}}},
          {"yaw_timeline", timeline},
      };
      server.publishState(s.dump());
    }
    next += std::chrono::milliseconds(10);
    std::this_thread::sleep_until(next);
  }
  g_stop = true;
  cameras.join();
  server.stop();
  const auto stats = server.stats();
  std::cout << "requests " << stats.requests << ", rejected " << stats.rejected << ", frames "
            << stats.frames_streamed << ", inputs " << stats.inputs << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "operator_page_demo: error: " << e.what() << "\n";
    return 1;
  }
}

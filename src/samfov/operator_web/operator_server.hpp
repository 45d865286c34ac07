#pragma once
/// @file
/// The operator's web page and its HTTP server (README "Teleoperation", "The operator's page").
/// The teleop loop owns one OperatorServer: it publishes camera JPEGs and a state JSON from its
/// threads and reads the page's commands through webInput() once per control period. Nothing
/// the server does (slow clients, bad requests, many streams) can block those calls for longer
/// than a short mutex section: a bad client only ever costs a server thread.
///
/// Endpoints (anything else: 404 for an unknown path, 405 with Allow for a wrong method):
///   GET  /                  the page (index.html; embedded in the library at build time)
///   GET  /operator.js       its script
///   GET  /operator.css      its style sheet
///   GET  /stream/cam0.mjpg  multipart/x-mixed-replace MJPEG of camera 0 (boundary samfovframe):
///   GET  /stream/cam1.mjpg  a part per published frame, at most stream_fps per client (the
///                           latest wins); 503 when 8 streams are open already
///   GET  /frame/cam0.jpg    the latest JPEG of a camera; 503 before the first
///   GET  /frame/cam1.jpg
///   GET  /api/state         the latest published state JSON (application/json); 503 before one
///   POST /api/input         the page's input, `{"axes": {"left_x": 0.5, ...}, "buttons":
///                           {"deadman": true, ...}}` (parseInputJson); 204 when accepted, 400
///                           with a one-line reason, 413 over max_body_bytes, 415 without
///                           Content-Type application/json
/// Requests whose Host is not a loopback name while the server is bound to a loopback address
/// (DNS rebinding) and POSTs with a foreign Origin get 403: another web page open in the
/// operator's browser must not drive the robot.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "samfov/operator_input/operator_input.hpp"

namespace samfov::teleop {

struct OperatorServerOptions {
  std::string host = "127.0.0.1";     // localhost by default: the page drives a robot
  int port = 8080;                    // 0: any free port (port() tells which)
  std::size_t max_body_bytes = 1024;  // larger POST bodies: 413 (an input is ~200 bytes)
  double stream_fps = 15.0;           // MJPEG frames per second per client at most
};

class OperatorServer {
 public:
  explicit OperatorServer(const OperatorServerOptions& options);
  ~OperatorServer();  // stops
  OperatorServer(const OperatorServer&) = delete;
  OperatorServer& operator=(const OperatorServer&) = delete;

  /// Binds and serves on its own threads (once per object). Throws samfov::Error("http
  /// <host>:<port>", "cannot listen: ...") when the address cannot be bound.
  void start();
  /// Ends the streams and the server, and joins its threads. Returns within ~0.2 s with only
  /// stream clients; an idle keep-alive or half-sent request holds it up to 2 s (httplib's
  /// keep-alive and read timeouts). Idempotent.
  void stop();
  /// The bound port (the chosen one with options.port = 0); 0 before start().
  int port() const;

  /// camera 0 = cam0, 1 = cam1 (anything else throws samfov::Error). Latest wins; cheap: a
  /// move into a shared buffer under a short lock.
  void publishFrame(int camera, std::vector<std::uint8_t> jpeg);
  /// Served verbatim at /api/state.
  void publishState(std::string json);

  /// The page's commands as an input source; read() never waits for the server.
  InputSource& webInput();

  struct Stats {
    long requests = 0;         // every answered request, including rejected ones
    long rejected = 0;         // answered with a 4xx or 5xx
    long frames_streamed = 0;  // MJPEG parts written, over all clients
    long inputs = 0;           // accepted POST /api/input
  };
  Stats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace samfov::teleop

// OperatorServer over real sockets on port 0: every endpoint, the input path into webInput(),
// rejections, garbage that is not HTTP, and stop() with a stream open.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "samfov/core/error.hpp"
#include "samfov/operator_web/operator_server.hpp"

namespace samfov::teleop {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

OperatorServerOptions anyPort() {
  OperatorServerOptions o;
  o.port = 0;
  return o;
}

httplib::Result postInput(httplib::Client& client, const std::string& body) {
  return client.Post("/api/input", body, "application/json");
}

// Sends `bytes` over a plain socket, optionally half-closes, and returns all that comes back
// until the server closes or 3 s pass.
std::string rawExchange(int port, const std::string& bytes, bool half_close) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  EXPECT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  timeval tv{3, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may close early: that is an accepted answer
    sent += static_cast<std::size_t>(n);
  }
  if (half_close) ::shutdown(fd, SHUT_WR);
  std::string reply;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return reply;
}

// A 4xx status line, or nothing (the server closed the connection).
/// Waits up to 2 s for `done` (the server counts a request in its logger, after the reply went
/// out, so a client can see the reply before the count).
template <typename Pred>
bool eventually(Pred done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!done() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return done();
}

bool rejected(const std::string& reply) {
  return reply.empty() || (reply.rfind("HTTP/1.1 4", 0) == 0);
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_.start();
    ASSERT_GT(server_.port(), 0);
  }
  httplib::Client client() {
    httplib::Client c("127.0.0.1", server_.port());
    c.set_read_timeout(5, 0);
    return c;
  }
  OperatorServer server_{anyPort()};
};

TEST_F(ServerTest, ServesThePageAndItsFilesWithoutExternalResources) {
  auto c = client();
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("/stream/cam0.mjpg"), std::string::npos);
  EXPECT_NE(page->body.find("/stream/cam1.mjpg"), std::string::npos);
  EXPECT_NE(page->body.find("/operator.js"), std::string::npos);
  for (const char* path : {"/operator.js", "/operator.css"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 200) << path;
    EXPECT_GT(r->body.size(), 1000u) << path;
  }
  auto js = c.Get("/operator.js");
  EXPECT_NE(js->body.find("/api/input"), std::string::npos);
  for (const std::string& body : {page->body, js->body, c.Get("/operator.css")->body}) {
    EXPECT_EQ(body.find("http://"), std::string::npos);
    EXPECT_EQ(body.find("https://"), std::string::npos);
  }
}

TEST_F(ServerTest, StateIsServedVerbatimAfterPublishAnd503Before) {
  auto c = client();
  auto before = c.Get("/api/state");
  ASSERT_TRUE(before);
  EXPECT_EQ(before->status, 503);
  const std::string json = R"({"t": 1.5, "input": {"status": "ok", "deadman": true}})";
  server_.publishState(json);
  auto after = c.Get("/api/state");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200);
  EXPECT_EQ(after->body, json);
  EXPECT_EQ(after->get_header_value("Content-Type"), "application/json");
  server_.publishState("{\"t\": 2}");
  EXPECT_EQ(c.Get("/api/state")->body, "{\"t\": 2}");
}

TEST_F(ServerTest, FrameIs503UntilPublishedThenTheLatestBytes) {
  auto c = client();
  EXPECT_EQ(c.Get("/frame/cam0.jpg")->status, 503);
  EXPECT_EQ(c.Get("/frame/cam1.jpg")->status, 503);
  const std::vector<std::uint8_t> a{0xff, 0xd8, 0x00, 0x01, 0x02, 0xff, 0xd9};
  const std::vector<std::uint8_t> b{0xff, 0xd8, 0x07, 0xff, 0xd9};
  server_.publishFrame(1, a);
  auto r = c.Get("/frame/cam1.jpg");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/jpeg");
  EXPECT_EQ(std::vector<std::uint8_t>(r->body.begin(), r->body.end()), a);
  EXPECT_EQ(c.Get("/frame/cam0.jpg")->status, 503);  // cameras are separate
  server_.publishFrame(1, b);
  r = c.Get("/frame/cam1.jpg");
  EXPECT_EQ(std::vector<std::uint8_t>(r->body.begin(), r->body.end()), b);
  EXPECT_THROW(server_.publishFrame(2, a), samfov::Error);
}

TEST(OperatorServer, MjpegStreamDeliversPartsWithTheBoundaryAtMostStreamFps) {
  OperatorServerOptions o = anyPort();
  o.stream_fps = 20.0;
  OperatorServer server(o);
  server.start();
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    for (std::uint8_t i = 0; publishing; ++i) {  // 200 Hz, far above stream_fps
      server.publishFrame(0, {0xff, 0xd8, i, i, 0xff, 0xd9});
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  httplib::Client c("127.0.0.1", server.port());
  std::string content_type;
  std::string received;
  const auto t0 = Clock::now();
  auto r = c.Get(
      "/stream/cam0.mjpg",
      [&](const httplib::Response& res) {
        content_type = res.get_header_value("Content-Type");
        return true;
      },
      [&](const char* data, std::size_t n) {
        received.append(data, n);
        return secondsSince(t0) < 1.0;
      });
  const double elapsed = secondsSince(t0);
  publishing = false;
  publisher.join();
  EXPECT_EQ(content_type, "multipart/x-mixed-replace; boundary=samfovframe");
  std::size_t parts = 0;
  long complete_parts = 0;
  std::size_t at = 0;
  const std::string head = "--samfovframe\r\nContent-Type: image/jpeg\r\nContent-Length: 6\r\n\r\n";
  while ((at = received.find(head, at)) != std::string::npos) {
    ++parts;
    if (at + head.size() + 8 <= received.size()) {
      ++complete_parts;
      const std::string body = received.substr(at + head.size(), 8);
      EXPECT_EQ(body.substr(0, 2), "\xff\xd8");
      EXPECT_EQ(body.substr(4, 4), "\xff\xd9\r\n");
    }
    at += head.size();
  }
  EXPECT_GE(parts, 2u);
  EXPECT_LE(static_cast<double>(parts), elapsed * o.stream_fps + 2.0) << parts << " parts";
  // The server counts a part once its last write returned, which may be just after the client
  // read it; a part whose body did not arrive before the client hung up may not count.
  EXPECT_TRUE(eventually([&] { return server.stats().frames_streamed >= complete_parts; }))
      << server.stats().frames_streamed << " of " << complete_parts;
}

TEST_F(ServerTest, PostedInputIsWhatWebInputReads) {
  InputSource& source = server_.webInput();
  EXPECT_EQ(source.describe(), "web page");
  const InputReading none = source.read(10.0);
  EXPECT_FALSE(none.connected);
  EXPECT_TRUE(std::isinf(none.last_event_s));
  auto c = client();
  auto r = postInput(
      c, R"({"axes": {"left_y": 1, "trigger_right": 0.5}, "buttons": {"deadman": true}})");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204);
  const InputReading got = source.read(10.0);
  EXPECT_TRUE(got.connected);
  EXPECT_DOUBLE_EQ(got.input.axes[kLeftY], 1.0);
  EXPECT_DOUBLE_EQ(got.input.axes[kTriggerRight], 0.5);
  EXPECT_DOUBLE_EQ(got.input.axes[kLeftX], 0.0);
  EXPECT_TRUE(got.input.buttons[kDeadman]);
  EXPECT_FALSE(got.input.buttons[kAutonomy]);
  EXPECT_LE(got.last_event_s, 10.0);
  EXPECT_GT(got.last_event_s, 10.0 - 0.5);
  // The age grows with the steady clock, so the loop's staleness timeout sees a closed tab.
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  const InputReading later = source.read(20.0);
  EXPECT_LT(later.last_event_s, 20.0 - 0.1);
  EXPECT_EQ(server_.stats().inputs, 1);
}

TEST_F(ServerTest, BadBodiesGet400WithAReasonAndLeaveTheInputAlone) {
  auto c = client();
  ASSERT_EQ(postInput(c, R"({"buttons": {"deadman": true}})")->status, 204);
  for (const char* body :
       {"garbage", "[]", R"({"axes": {"left_x": 3}})", R"({"axes": {"left_x": "1"}})",
        R"({"buttons": {"deadman": 1}})", R"({"axes": {"nope": 0}})", R"({"other": {}})",
        R"({"axes": {"trigger_left": -0.5}})"}) {
    auto r = postInput(c, body);
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->status, 400) << body;
    EXPECT_EQ(r->body.find('\n'), r->body.size() - 1) << body;  // one line
  }
  EXPECT_TRUE(server_.webInput().read(0.0).input.buttons[kDeadman]);
  auto wrong_type = c.Post("/api/input", R"({"axes": {}})", "text/plain");
  EXPECT_EQ(wrong_type->status, 415);
  EXPECT_EQ(server_.stats().inputs, 1);
  EXPECT_TRUE(eventually([&] { return server_.stats().rejected >= 9; }))
      << server_.stats().rejected;
}

TEST_F(ServerTest, OversizedBodyIs413AndServingGoesOn) {
  auto c = client();
  std::string big = R"({"axes": {"left_x": 0.5}, "pad": ")" + std::string(2000, 'x') + "\"}";
  auto r = postInput(c, big);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  auto c2 = client();
  EXPECT_EQ(postInput(c2, R"({"axes": {"left_x": 0.5}})")->status, 204);
  EXPECT_DOUBLE_EQ(server_.webInput().read(0.0).input.axes[kLeftX], 0.5);
}

TEST_F(ServerTest, UnknownPathsAre404WrongMethods405) {
  auto c = client();
  for (const char* path : {"/index.htm", "/api", "/api/state/x", "/stream/cam2.mjpg",
                           "/frame/cam0Xjpg", "/../etc/passwd", "/operator.js.map"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
  }
  auto get_input = c.Get("/api/input");
  EXPECT_EQ(get_input->status, 405);
  EXPECT_EQ(get_input->get_header_value("Allow"), "POST");
  auto post_state = c.Post("/api/state", "{}", "application/json");
  EXPECT_EQ(post_state->status, 405);
  EXPECT_EQ(post_state->get_header_value("Allow"), "GET, HEAD");
  EXPECT_EQ(c.Delete("/")->status, 405);
  EXPECT_EQ(c.Put("/api/input", "{}", "application/json")->status, 405);
}

TEST_F(ServerTest, ForeignHostAndOriginAre403) {
  auto c = client();
  auto rebound = c.Get("/api/state", {{"Host", "evil.example:8080"}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  auto cross = c.Post("/api/input", {{"Origin", "http://evil.example"}}, "{}", "application/json");
  ASSERT_TRUE(cross);
  EXPECT_EQ(cross->status, 403);
  const std::string self = "http://127.0.0.1:" + std::to_string(server_.port());
  auto same = c.Post("/api/input", {{"Origin", self}}, "{}", "application/json");
  EXPECT_EQ(same->status, 204);
}

TEST_F(ServerTest, GarbageOverAPlainSocketIsRejectedAndServingGoesOn) {
  const int port = server_.port();
  using namespace std::string_literals;
  // Each sent whole, then the write side closed (a client that is done).
  for (const std::string& garbage : {
           "\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03"s,  // a TLS ClientHello's start
           "HELLO WORLD\r\n\r\n"s,
           "GET / HTTP/1.1\r\nX-Long: "s + std::string(100000, 'a') + "\r\n\r\n",
           "GET /"s + std::string(100000, 'a') + " HTTP/1.1\r\n\r\n",
           "GET /api/sta"s,
           "POST /api/input HTTP/1.1\r\nContent-Type: application/json\r\n"
           "Content-Length: 100\r\n\r\n{"s,
           "POST /api/input HTTP/1.1\r\nContent-Type: application/json\r\n"
           "Content-Length: 99999999999\r\n\r\n{"s,
           "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: -5\r\n\r\n"s,
       }) {
    const std::string reply = rawExchange(port, garbage, true);
    EXPECT_TRUE(rejected(reply)) << garbage.substr(0, 40) << " -> " << reply.substr(0, 40);
  }
  std::string binary(4096, '\0');
  for (std::size_t i = 0; i < binary.size(); ++i) binary[i] = static_cast<char>(i * 131 + 7);
  EXPECT_TRUE(rejected(rawExchange(port, binary, true)));
  // A request that never ends (the client keeps the connection open) is dropped within
  // httplib's read and keep-alive timeouts (2 s each), not served or held forever.
  const auto t0 = Clock::now();
  EXPECT_TRUE(rejected(rawExchange(port, "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n", false)));
  EXPECT_LT(secondsSince(t0), 5.0);
  // Still serving, and the garbage reached no input.
  server_.publishState("{\"ok\": true}");
  auto c = client();
  auto r = c.Get("/api/state");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, "{\"ok\": true}");
  EXPECT_FALSE(server_.webInput().read(0.0).connected);
  EXPECT_EQ(server_.stats().inputs, 0);
}

// The loop's read() runs at 1 kHz while POSTs hammer the lock: it must never see a torn input
// (all axes of one POST are equal) and must not wait for the server.
TEST_F(ServerTest, ReadIsConsistentAndDoesNotWaitWhileInputsArrive) {
  std::atomic<bool> run{true};
  std::vector<std::thread> posters;
  for (int k = 0; k < 2; ++k) {
    posters.emplace_back([&, k] {
      auto c = client();
      for (int i = 0; run; ++i) {
        const std::string v = (i + k) % 2 ? "0.25" : "-0.75";
        postInput(c, "{\"axes\": {\"left_x\": " + v + ", \"left_y\": " + v + ", \"right_x\": " + v +
                         ", \"right_y\": " + v + "}}");
      }
    });
  }
  long reads = 0, slow = 0, torn = 0;
  const auto t0 = Clock::now();
  while (secondsSince(t0) < 0.5) {
    const auto r0 = Clock::now();
    const InputReading r = server_.webInput().read(secondsSince(t0));
    if (secondsSince(r0) > 0.002) ++slow;
    const auto& a = r.input.axes;
    if (a[kLeftX] != a[kLeftY] || a[kLeftX] != a[kRightX] || a[kLeftX] != a[kRightY]) ++torn;
    ++reads;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  run = false;
  for (auto& t : posters) t.join();
  EXPECT_EQ(torn, 0);
  EXPECT_LT(slow, reads / 100 + 1) << slow << " of " << reads << " reads over 2 ms";
  EXPECT_GT(server_.stats().inputs, 10);
}

TEST(OperatorServer, StopReturnsPromptlyWithAStreamClientConnected) {
  OperatorServer server(anyPort());
  server.start();
  server.publishFrame(1, {0xff, 0xd8, 0xff, 0xd9});
  std::atomic<int> bytes{0};
  std::atomic<bool> got_first{false};
  std::thread viewer([&] {
    httplib::Client c("127.0.0.1", server.port());
    c.set_read_timeout(30, 0);
    c.Get("/stream/cam1.mjpg", [&](const char*, std::size_t n) {
      bytes += static_cast<int>(n);
      got_first = true;
      return true;
    });
  });
  const auto wait0 = Clock::now();
  while (!got_first && secondsSince(wait0) < 5.0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(got_first);
  const auto t0 = Clock::now();
  server.stop();
  const double took = secondsSince(t0);
  viewer.join();  // the stream ended: the client's Get returned
  EXPECT_LT(took, 1.0);
  EXPECT_GT(bytes, 0);
  server.stop();  // idempotent
}

TEST(OperatorServer, ClientDisconnectEndsItsStream) {
  OperatorServer server(anyPort());
  server.start();
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    while (publishing) {
      server.publishFrame(0, std::vector<std::uint8_t>(20000, 0x55));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  for (int i = 0; i < 3; ++i) {  // a viewer that leaves after a few parts, three times
    httplib::Client c("127.0.0.1", server.port());
    int chunks = 0;
    c.Get("/stream/cam0.mjpg", [&](const char*, std::size_t) { return ++chunks < 3; });
  }
  // The server noticed (no SIGPIPE, no leaked stream): more streams than the cap still open.
  for (int i = 0; i < 10; ++i) {
    httplib::Client c("127.0.0.1", server.port());
    int chunks = 0;
    auto r = c.Get("/stream/cam0.mjpg", [&](const char*, std::size_t) { return ++chunks < 2; });
    EXPECT_GE(chunks, 1) << "stream " << i;
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  publishing = false;
  publisher.join();
  EXPECT_EQ(server.stats().rejected, 0);
}

TEST(OperatorServer, StartThrowsWhenThePortIsTaken) {
  OperatorServer first(anyPort());
  first.start();
  OperatorServerOptions o;
  o.port = first.port();
  OperatorServer second(o);
  try {
    second.start();
    FAIL() << "bound a taken port";
  } catch (const samfov::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("http 127.0.0.1:" + std::to_string(o.port)), std::string::npos) << what;
    EXPECT_NE(what.find("cannot listen"), std::string::npos) << what;
  }
  OperatorServerOptions bad;
  bad.stream_fps = 0.0;
  EXPECT_THROW(OperatorServer{bad}, samfov::Error);
}

}  // namespace
}  // namespace samfov::teleop

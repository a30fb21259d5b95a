// The live page's server (view::LiveServer) over real loopback sockets: the page and its
// files, /state, /events, /report, a 404, an address refused, a port in use, 20 clients at
// once, and clients that stop reading while states are published.

#include "plumb/view/live_server.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <vector>

#include "plumb/core/error.hpp"
#include "support/test_support.hpp"
#include "view/view_support.hpp"

namespace plumb::view {
namespace {

using test::http_get;

std::string state_json(int n) { return "{\n  \"n\": " + std::to_string(n) + "\n}\n"; }

TEST(LiveServer, ServesThePageTheStateAndNothingElse) {
  LiveServer server({});
  ASSERT_GT(server.port(), 0);
  EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/");
  server.publish(state_json(1));
  const auto page = http_get(server.port(), "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("<title>plumb live view</title>"), std::string::npos);
  EXPECT_NE(page.head.find("text/html"), std::string::npos);
  for (const char* f : {"/live.js", "/live.css"}) EXPECT_EQ(http_get(server.port(), f).status, 200);
  const auto state = http_get(server.port(), "/state");
  EXPECT_EQ(state.status, 200);
  EXPECT_EQ(state.body, state_json(1));
  for (const char* p : {"/nope", "/index.html", "/../etc/passwd", "/state/x", "/live.json"}) {
    const auto r = http_get(server.port(), p);
    EXPECT_EQ(r.status, 404) << p;
    EXPECT_NE(r.body.find("not found"), std::string::npos) << p;
  }
  EXPECT_EQ(http_get(server.port(), "/report").status, 404);  // none yet
  server.set_report("<html>report</html>");
  const auto report = http_get(server.port(), "/report");
  EXPECT_EQ(report.status, 200);
  EXPECT_EQ(report.body, "<html>report</html>");
}

TEST(LiveServer, EventsPushEachNewState) {
  ServerOptions o;
  o.push_hz = 20;
  LiveServer server(o);
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    for (int n = 1; !done; ++n) {
      server.publish(state_json(n));
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
  });
  const auto r = http_get(server.port(), "/events", 1.5);
  done = true;
  publisher.join();
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.head.find("text/event-stream"), std::string::npos);
  // Each event one state, its lines as data: fields, in publishing order.
  const std::size_t events = test::count_of(r.body, "data: {");
  EXPECT_GE(events, 3u) << r.body;
  int last = 0, first = 0;
  for (std::size_t p = r.body.find("data:   \"n\": "); p != std::string::npos;
       p = r.body.find("data:   \"n\": ", p + 1)) {
    const int n = std::stoi(r.body.substr(p + 13));
    if (!first) first = n;
    EXPECT_GT(n, last);
    last = n;
  }
  EXPECT_GT(last, first);
}

TEST(LiveServer, ReplayStateAtATime) {
  ServerOptions o;
  o.state_at = [](double t) { return "{\"t\": " + std::to_string(t) + "}"; };
  LiveServer server(o);
  EXPECT_EQ(http_get(server.port(), "/state?t=12.5").body, "{\"t\": 12.500000}");
  EXPECT_EQ(http_get(server.port(), "/state?t=abc").status, 400);
}

TEST(LiveServer, AnAddressNotLoopbackIsRefusedWithoutAllowAny) {
  ServerOptions o;
  o.endpoint = parse_endpoint("0.0.0.0:0");
  try {
    LiveServer server(o);
    FAIL() << "served 0.0.0.0 without allow_any";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a loopback address"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--view-any"), std::string::npos);
  }
  o.allow_any = true;
  LiveServer any(o);
  EXPECT_EQ(http_get(any.port(), "/").status, 200);  // reached over loopback too
  EXPECT_TRUE(is_loopback("127.0.0.1"));
  EXPECT_TRUE(is_loopback("127.1.2.3"));
  EXPECT_TRUE(is_loopback("::1"));
  EXPECT_TRUE(is_loopback("localhost"));
  EXPECT_FALSE(is_loopback("192.168.1.2"));
  EXPECT_FALSE(is_loopback("::"));
}

TEST(LiveServer, EndpointsParse) {
  EXPECT_EQ(parse_endpoint("127.0.0.1:8080").port, 8080);
  EXPECT_EQ(parse_endpoint("127.0.0.1:8080").host, "127.0.0.1");
  EXPECT_EQ(parse_endpoint("8080").host, "127.0.0.1");
  EXPECT_EQ(parse_endpoint(":9000").port, 9000);
  EXPECT_EQ(parse_endpoint("[::1]:81").host, "::1");
  EXPECT_EQ(parse_endpoint("localhost").port, 0);
  EXPECT_THROW(parse_endpoint("127.0.0.1:http"), InputError);
  EXPECT_THROW(parse_endpoint("127.0.0.1:70000"), InputError);
  EXPECT_THROW(parse_endpoint("::1:80"), InputError);
  EXPECT_THROW(parse_endpoint("[::1"), InputError);
}

TEST(LiveServer, APortInUseIsNamed) {
  const test::HeldPort held;
  ASSERT_GT(held.port(), 0);
  const int port = held.port();
  ServerOptions o;
  o.endpoint.port = port;
  try {
    LiveServer server(o);
    FAIL() << "bound a port in use";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--view 127.0.0.1:" + std::to_string(port) + ": is in use");
  }
}

TEST(LiveServer, TwentyClientsAtOnceEachServed) {
  ServerOptions o;
  o.push_hz = 10;
  LiveServer server(o);
  server.publish(state_json(1));
  std::atomic<bool> done{false};
  std::thread publisher([&] {
    for (int n = 2; !done; ++n) {
      server.publish(state_json(n));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  constexpr int kClients = 20;
  std::vector<test::HttpReply> events(kClients), states(kClients);
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i)
    clients.emplace_back([&, i] {
      events[i] = http_get(server.port(), "/events", 1.5);
      states[i] = http_get(server.port(), "/state", 5);
    });
  for (auto& c : clients) c.join();
  done = true;
  publisher.join();
  for (int i = 0; i < kClients; ++i) {
    EXPECT_EQ(events[i].status, 200) << i;
    EXPECT_GE(test::count_of(events[i].body, "data: {"), 2u) << i;
    EXPECT_EQ(states[i].status, 200) << i;
  }
}

TEST(LiveServer, AClientThatStopsReadingBlocksNeitherPublishNorOthers) {
  ServerOptions o;
  o.push_hz = 50;
  o.write_timeout_s = 2;
  LiveServer server(o);
  const std::string big = "{\"pad\": \"" + std::string(20000, 'x') + "\"}\n";
  std::vector<std::unique_ptr<test::StalledClient>> stalled;
  for (int i = 0; i < 3; ++i) {
    stalled.push_back(std::make_unique<test::StalledClient>(server.port(), "/events"));
    ASSERT_TRUE(stalled.back()->connected());
  }
  // 3 s of states at 100 Hz: the stalled clients' buffers fill within the first few; every
  // publish still returns at once and another client is still served.
  double worst_publish_s = 0;
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  int n = 0;
  while (std::chrono::steady_clock::now() < t_end) {
    const auto t0 = std::chrono::steady_clock::now();
    server.publish(big + std::to_string(n++));
    worst_publish_s =
        std::max(worst_publish_s,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // A publish that waited on a stalled client would take the 2 s write timeout; a mutex swap
  // takes microseconds. A quarter of the timeout tells them apart under any load.
  EXPECT_LT(worst_publish_s, 0.5);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = http_get(server.port(), "/state", 5);
  EXPECT_EQ(r.status, 200);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_EQ(r.body, big + std::to_string(n - 1));
}

}  // namespace
}  // namespace plumb::view

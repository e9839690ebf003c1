// The live viewer's HTTP server (engine/view): its page, scene, frames and event streams, its
// controls' routing and errors, and that it survives many streams and browsers that vanish.

#include "speedy/engine/view_server.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "support/http_client.hpp"

namespace speedy::engine {
namespace {

using test::connectLoopback;
using test::receiveFrom;
using test::sendRaw;

std::string get(int port, const std::string& path) {
  return sendRaw(port, "GET " + path + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
}

std::string post(int port, const std::string& path) {
  return sendRaw(
      port,
      "POST " + path + " HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
}

int statusOf(const std::string& reply) { return test::parseReply(reply).status; }
std::string bodyOf(const std::string& reply) { return test::parseReply(reply).body; }

struct Recorded {
  std::mutex mutex;
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> calls;
};

ControlHandler recordingHandler(Recorded& recorded) {
  return [&recorded](const std::string& command, const std::map<std::string, std::string>& params) {
    {
      std::lock_guard<std::mutex> lock(recorded.mutex);
      recorded.calls.emplace_back(command, params);
    }
    if (command == "bad") throw std::invalid_argument("x 'q' is not a finite number");
    if (command == "unknown") return ControlReply{404, "unknown control 'unknown'"};
    return ControlReply{200, "done " + command};
  };
}

TEST(ListenAddressTest, ParsesPortAndAddressAndRefusesTheRest) {
  const ListenAddress port_only = parseListenAddress("8080", "--listen");
  EXPECT_EQ(port_only.host, "127.0.0.1");
  EXPECT_EQ(port_only.port, 8080);
  const ListenAddress both = parseListenAddress("0.0.0.0:0", "--listen");
  EXPECT_EQ(both.host, "0.0.0.0");
  EXPECT_EQ(both.port, 0);
  for (const std::string bad : {"", "http", "1:2:3", "70000", "host:", ":80", "80 "}) {
    try {
      parseListenAddress(bad, "--view");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("--view '" + bad + "'"), std::string::npos)
          << error.what();
    }
  }
}

TEST(ViewServerTest, ServesThePageTheSceneAndTheNewestFrame) {
  const nlohmann::json scene = {{"mode", "simulation"}, {"title", "t"}};
  ViewServer server({"127.0.0.1", 0}, scene, {});
  ASSERT_GT(server.port(), 0);
  EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/");

  const std::string page = get(server.port(), "/");
  EXPECT_EQ(statusOf(page), 200);
  EXPECT_NE(page.find("<canvas id=\"lab\""), std::string::npos);
  EXPECT_EQ(page.find("http://"), std::string::npos) << "the page must load nothing from outside";
  EXPECT_EQ(page.find("https://"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(bodyOf(get(server.port(), "/scene.json"))), scene);

  EXPECT_EQ(statusOf(get(server.port(), "/frame.jpg")), 204) << "no image yet: nothing to show";
  server.publishFrame(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 200, 0)));
  const std::string frame = get(server.port(), "/frame.jpg");
  EXPECT_EQ(statusOf(frame), 200);
  EXPECT_NE(frame.find("Content-Type: image/jpeg"), std::string::npos);
  EXPECT_EQ(bodyOf(frame).substr(0, 2), "\xff\xd8");

  server.publish("cycle", {{"t", 1.5}});
  server.publish("control", {{"paused", true}});
  server.publish("cycle", {{"t", 1.6}});
  const nlohmann::json state = nlohmann::json::parse(bodyOf(get(server.port(), "/state.json")));
  EXPECT_EQ(state["cycle"]["t"], 1.6);
  EXPECT_EQ(state["control"]["paused"], true);
}

TEST(ViewServerTest, RoutesControlsAndAnswersBadRequestsWithA4xxThatSaysWhy) {
  Recorded recorded;
  ViewServer server({"127.0.0.1", 0}, nlohmann::json::object(), recordingHandler(recorded));
  const int port = server.port();

  const std::string ok = post(port, "/control/drop?x=100&y=-20&heading=90");
  EXPECT_EQ(statusOf(ok), 200) << ok;
  EXPECT_EQ(nlohmann::json::parse(bodyOf(ok))["message"], "done drop");
  ASSERT_EQ(recorded.calls.size(), 1u);
  EXPECT_EQ(recorded.calls[0].first, "drop");
  EXPECT_EQ(recorded.calls[0].second,
            (std::map<std::string, std::string>{{"x", "100"}, {"y", "-20"}, {"heading", "90"}}));

  const std::string thrown = post(port, "/control/bad?x=q");
  EXPECT_EQ(statusOf(thrown), 400);
  EXPECT_EQ(nlohmann::json::parse(bodyOf(thrown))["error"], "x 'q' is not a finite number");
  EXPECT_EQ(statusOf(post(port, "/control/unknown")), 404);
  const std::string twice = post(port, "/control/speed?x=1&x=2");
  EXPECT_EQ(statusOf(twice), 400);
  EXPECT_NE(bodyOf(twice).find("'x' given twice"), std::string::npos) << twice;
  EXPECT_EQ(statusOf(get(port, "/control/pause")), 405) << "a control is never a GET";
  EXPECT_EQ(statusOf(post(port, "/control/Pause!")), 404);
  const std::string missing = get(port, "/no/such/page");
  EXPECT_EQ(statusOf(missing), 404);
  EXPECT_NE(bodyOf(missing).find("no such page: /no/such/page"), std::string::npos);
  // Not HTTP at all; a POST without its length; a body beyond the limit.
  const std::string not_http = sendRaw(port, "BLAH BLAH\r\n\r\n");
  EXPECT_EQ(statusOf(not_http), 400);
  EXPECT_NE(bodyOf(not_http).find("not an HTTP request"), std::string::npos) << not_http;
  const std::string no_length =
      sendRaw(port, "POST /control/pause HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(statusOf(no_length), 411);
  EXPECT_NE(bodyOf(no_length).find("Content-Length"), std::string::npos) << no_length;
  // The announced length alone is refused: no body follows, so the server closes with nothing
  // unread (unread bytes would make the kernel reset the connection, and the reply could be lost).
  const std::string too_long = sendRaw(port,
                                       "POST /control/pause HTTP/1.1\r\nHost: x\r\nContent-Length: "
                                       "1000000\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(statusOf(too_long), 413);
  EXPECT_NE(bodyOf(too_long).find("announced 1000000"), std::string::npos) << too_long;
  // Only the well-formed requests reached the handler; the server still serves.
  EXPECT_EQ(recorded.calls.size(), 3u);
  EXPECT_EQ(statusOf(get(port, "/scene.json")), 200);
}

TEST(ViewServerTest, EventStreamsGetTheHistoryThenLiveEventsAndAStreamThatConnectsLateToo) {
  ViewServer server({"127.0.0.1", 0}, nlohmann::json::object(), {});
  server.publish("trial", {{"trial", 1}});
  const int early = connectLoopback(server.port());
  const std::string request = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";
  ::send(early, request.data(), request.size(), MSG_NOSIGNAL);
  std::string seen = receiveFrom(early, 2.0, 1);
  EXPECT_NE(seen.size(), 0u);
  server.publish("cycle", {{"t", 0.1}});
  seen += receiveFrom(early, 1.0);
  EXPECT_NE(seen.find("text/event-stream"), std::string::npos) << seen;
  EXPECT_NE(seen.find("event: cycle\ndata: {\"t\":0.1}\n\n"), std::string::npos) << seen;

  server.clearHistory();
  server.publish("cycle", {{"t", 0.2}});
  const int late = connectLoopback(server.port());
  ::send(late, request.data(), request.size(), MSG_NOSIGNAL);
  const std::string late_seen = receiveFrom(late, 1.5);
  EXPECT_NE(late_seen.find("\"t\":0.2"), std::string::npos) << late_seen;
  EXPECT_EQ(late_seen.find("\"trial\":1"), std::string::npos) << "the history was cleared";
  EXPECT_EQ(server.openStreams(), 2);
  ::close(early);
  ::close(late);
}

TEST(ViewServerTest, SurvivesManyTabsAndBrowsersThatGoAway) {
  ViewServer server({"127.0.0.1", 0}, nlohmann::json::object(), {});
  constexpr int kTabs = 40;
  std::vector<int> tabs;
  const std::string request = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";
  for (int tab = 0; tab < kTabs; ++tab) {
    tabs.push_back(connectLoopback(server.port()));
    ASSERT_GE(tabs.back(), 0);
    ::send(tabs.back(), request.data(), request.size(), MSG_NOSIGNAL);
  }
  server.publish("cycle", {{"t", 1.0}});
  for (const int tab : tabs) {
    std::string seen;
    for (int tries = 0; tries < 40 && seen.find("\"t\":1.0") == std::string::npos; ++tries) {
      seen += receiveFrom(tab, 0.1);
    }
    EXPECT_NE(seen.find("\"t\":1.0"), std::string::npos) << "a tab did not get the event";
  }
  EXPECT_EQ(server.openStreams(), kTabs);
  // Every browser goes away at once, half of them with a reset, while events keep coming.
  for (int tab = 0; tab < kTabs; ++tab) {
    if (tab % 2 == 0) {
      linger reset{1, 0};
      ::setsockopt(tabs[tab], SOL_SOCKET, SO_LINGER, &reset, sizeof reset);
    }
    ::close(tabs[tab]);
  }
  for (int event = 0; event < 50 && server.openStreams() > 0; ++event) {
    server.publish("cycle", {{"t", 2.0 + event}});
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(server.openStreams(), 0) << "streams of closed connections were not ended";
  EXPECT_EQ(statusOf(get(server.port(), "/scene.json")), 200);
}

TEST(ViewServerTest, RefusesAnAddressInUseNamingIt) {
  ViewServer first({"127.0.0.1", 0}, nlohmann::json::object(), {});
  try {
    ViewServer second({"127.0.0.1", first.port()}, nlohmann::json::object(), {});
    ADD_FAILURE() << "a second server bound the same port";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace speedy::engine

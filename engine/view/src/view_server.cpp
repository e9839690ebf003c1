#include "speedy/engine/view_server.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <regex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <httplib.h>
#include <sys/socket.h>
#include <opencv2/imgcodecs.hpp>

namespace speedy::engine {

namespace {

// An event stream with nothing new sends an SSE comment this often, so that a browser that went
// away is noticed (the write fails) and its thread freed.
constexpr auto kKeepAlive = std::chrono::seconds(1);
// Threads serving requests: every open event stream holds one.
constexpr std::size_t kServerThreads = 64;
constexpr std::size_t kMaxRequestBytes = 64 * 1024;
constexpr int kJpegQuality = 85;

struct Event {
  std::uint64_t seq = 0;
  std::string text;  // "event: NAME\ndata: JSON\n\n"
};

void replyJson(httplib::Response& response, int status, const nlohmann::json& body) {
  response.status = status;
  response.set_content(body.dump(), "application/json");
  response.set_header("Cache-Control", "no-store");
}

}  // namespace

ListenAddress parseListenAddress(const std::string& text, const std::string& flag) {
  static const std::regex kForm(R"(^(?:([A-Za-z0-9.\-]+):)?([0-9]{1,5})$)");
  std::smatch match;
  if (!std::regex_match(text, match, kForm)) {
    throw std::invalid_argument(flag + " '" + text + "': expected [ADDR:]PORT, e.g. 8080 or " +
                                "127.0.0.1:8080");
  }
  ListenAddress address;
  if (match[1].matched) address.host = match[1];
  address.port = std::stoi(match[2]);
  if (address.port > 65535) {
    throw std::invalid_argument(flag + " '" + text + "': the port must be 0..65535");
  }
  return address;
}

struct ViewServer::Impl {
  httplib::Server server;
  std::thread thread;
  std::atomic<bool> listen_returned{false};
  std::string host;
  int port = 0;
  nlohmann::json scene;
  ControlHandler control;

  mutable std::mutex mutex;
  std::condition_variable changed;
  std::deque<Event> history;
  nlohmann::json latest = nlohmann::json::object();  // the newest event of each name
  std::uint64_t next_seq = 1;
  bool stopping = false;
  int open_streams = 0;
  cv::Mat frame;
  std::uint64_t frame_seq = 0;
  std::function<cv::Mat(int)> frame_at;

  // The events after `seen` (all that the history still holds), waiting up to kKeepAlive for one.
  std::string eventsAfter(std::uint64_t& seen) {
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait_for(lock, kKeepAlive,
                     [&] { return stopping || (!history.empty() && history.back().seq > seen); });
    std::string text;
    for (const Event& event : history) {
      if (event.seq > seen) text += event.text;
    }
    if (!history.empty()) seen = std::max(seen, history.back().seq);
    return text;
  }

  void serveEvents(httplib::Response& response) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++open_streams;
    }
    auto seen = std::make_shared<std::uint64_t>(0);
    response.set_header("Cache-Control", "no-store");
    response.set_chunked_content_provider(
        "text/event-stream",
        [this, seen](std::size_t, httplib::DataSink& sink) {
          std::string text = eventsAfter(*seen);
          {
            std::lock_guard<std::mutex> lock(mutex);
            if (stopping) return false;
          }
          if (text.empty()) text = ": keep-alive\n\n";
          return sink.is_writable() && sink.write(text.data(), text.size());
        },
        [this](bool) {
          std::lock_guard<std::mutex> lock(mutex);
          --open_streams;
        });
  }

  void serveFrame(const httplib::Request& request, httplib::Response& response) {
    cv::Mat image;
    std::uint64_t seq = 0;
    if (frame_at) {
      const std::string text = request.get_param_value("i");
      static const std::regex kIndex("[0-9]{1,9}");
      if (!std::regex_match(text, kIndex)) {
        replyJson(response, 400, {{"error", "frame index i '" + text + "': give 0, 1, 2, ..."}});
        return;
      }
      image = frame_at(std::stoi(text));
      seq = std::stoull(text);
      if (image.empty()) {
        replyJson(response, 404, {{"error", "no frame " + text + " in the video"}});
        return;
      }
    } else {
      std::lock_guard<std::mutex> lock(mutex);
      image = frame;
      seq = frame_seq;
    }
    // No camera image (yet, or ever: a robot run whose vision is a TCP server) is nothing to
    // show, not a failed request: a 404 would be an error in the page's console every cycle.
    if (image.empty()) {
      response.status = 204;
      return;
    }
    std::vector<unsigned char> jpeg;
    cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, kJpegQuality});
    response.set_content(std::string(jpeg.begin(), jpeg.end()), "image/jpeg");
    response.set_header("Cache-Control", "no-store");
    response.set_header("X-Frame-Seq", std::to_string(seq));
  }

  void serveControl(const httplib::Request& request, httplib::Response& response) {
    const std::string command = request.matches[1];
    std::map<std::string, std::string> params;
    for (const auto& [name, value] : request.params) {
      if (!params.emplace(name, value).second) {
        replyJson(response, 400, {{"error", "parameter '" + name + "' given twice"}});
        return;
      }
    }
    ControlReply reply;
    try {
      reply = control ? control(command, params) : ControlReply{404, "this run has no controls"};
    } catch (const std::invalid_argument& error) {
      reply = {400, error.what()};
    } catch (const std::exception& error) {
      reply = {500, error.what()};
    }
    if (reply.status == 200) {
      replyJson(response, 200, {{"ok", true}, {"message", reply.message}});
    } else {
      replyJson(response, reply.status, {{"error", reply.message}});
    }
  }
};

ViewServer::ViewServer(const ListenAddress& address, nlohmann::json scene, ControlHandler control)
    : impl_(std::make_unique<Impl>()) {
  Impl& impl = *impl_;
  impl.host = address.host;
  impl.scene = std::move(scene);
  impl.control = std::move(control);
  httplib::Server& server = impl.server;
  server.new_task_queue = [] { return new httplib::ThreadPool(kServerThreads); };
  server.set_payload_max_length(kMaxRequestBytes);
  // SO_REUSEADDR (a port in TIME_WAIT can be bound again) but not cpp-httplib's default
  // SO_REUSEPORT, with which a second server would share a port that another one serves.
  server.set_socket_options([](int socket) {
    int yes = 1;
    ::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  // Refused before the body is read, so the client hears why at once: a POST that says neither
  // its length nor that it is chunked has a body that ends only when the client closes, and one
  // beyond the limit would be read and thrown away; cpp-httplib would wait the whole read timeout
  // for either.
  server.set_pre_routing_handler([](const httplib::Request& request, httplib::Response& response) {
    if (request.method != "POST" || request.get_header_value("Transfer-Encoding") == "chunked") {
      return httplib::Server::HandlerResponse::Unhandled;
    }
    if (!request.has_header("Content-Length")) {
      replyJson(
          response, 411,
          {{"error", "a POST needs a Content-Length header (0 for a control without a body)"}});
      return httplib::Server::HandlerResponse::Handled;
    }
    if (request.get_header_value<std::uint64_t>("Content-Length") > kMaxRequestBytes) {
      replyJson(response, 413,
                {{"error", "a request body is at most " + std::to_string(kMaxRequestBytes) +
                               " bytes; this one announced " +
                               request.get_header_value("Content-Length")}});
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  server.Get("/", [](const httplib::Request&, httplib::Response& response) {
    response.set_content(viewPageHtml(), "text/html; charset=utf-8");
  });
  server.Get("/scene.json", [&impl](const httplib::Request&, httplib::Response& response) {
    replyJson(response, 200, impl.scene);
  });
  server.Get("/state.json", [&impl](const httplib::Request&, httplib::Response& response) {
    std::lock_guard<std::mutex> lock(impl.mutex);
    replyJson(response, 200, impl.latest);
  });
  server.Get("/events", [&impl](const httplib::Request&, httplib::Response& response) {
    impl.serveEvents(response);
  });
  server.Get("/frame.jpg", [&impl](const httplib::Request& request, httplib::Response& response) {
    impl.serveFrame(request, response);
  });
  server.Post(R"(/control/([a-z_]+))",
              [&impl](const httplib::Request& request, httplib::Response& response) {
                impl.serveControl(request, response);
              });
  server.Get(R"(/control/.*)", [](const httplib::Request&, httplib::Response& response) {
    replyJson(response, 405, {{"error", "controls are POST requests"}});
  });
  server.set_error_handler([](const httplib::Request& request, httplib::Response& response) {
    if (!response.body.empty()) return;
    const std::string what = response.status == 404 ? "no such page: " + request.path
                             : request.path.empty() ? std::string("not an HTTP request")
                                                    : "bad request for " + request.path;
    replyJson(response, response.status, {{"error", what}});
  });

  impl.port = address.port == 0
                  ? server.bind_to_any_port(address.host)
                  : (server.bind_to_port(address.host, address.port) ? address.port : -1);
  if (impl.port < 0) {
    throw std::runtime_error("cannot listen on " + address.host + ":" +
                             std::to_string(address.port) +
                             " (in use, or not an address of this machine)");
  }
  impl.thread = std::thread([&impl] {
    impl.server.listen_after_bind();
    impl.listen_returned = true;
  });
  // Serving before returning: a stop() that came before listen_after_bind() began would be lost,
  // and the destructor would wait for ever.
  while (!server.is_running() && !impl.listen_returned) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!server.is_running()) {
    impl.thread.join();
    throw std::runtime_error("cannot serve on " + address.host + ":" + std::to_string(impl.port));
  }
}

ViewServer::~ViewServer() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->changed.notify_all();
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int ViewServer::port() const { return impl_->port; }

std::string ViewServer::url() const {
  return "http://" + impl_->host + ":" + std::to_string(impl_->port) + "/";
}

void ViewServer::publish(const std::string& event, const nlohmann::json& data) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->history.push_back(
        {impl_->next_seq++, "event: " + event + "\ndata: " + data.dump() + "\n\n"});
    impl_->latest[event] = data;
    while (impl_->history.size() > kHistoryEvents) impl_->history.pop_front();
  }
  impl_->changed.notify_all();
}

void ViewServer::clearHistory() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->history.clear();
}

void ViewServer::publishFrame(const cv::Mat& image_bgr) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  image_bgr.copyTo(impl_->frame);
  ++impl_->frame_seq;
}

void ViewServer::setFrameSource(std::function<cv::Mat(int index)> frame_at) {
  impl_->frame_at = std::move(frame_at);
}

int ViewServer::openStreams() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->open_streams;
}

}  // namespace speedy::engine

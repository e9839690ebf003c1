#pragma once
// The live viewer's HTTP server (`speedy view`, `speedy view --replay`): one page whose
// HTML, JavaScript and CSS are compiled into the binary, the scene it draws (/scene.json), the live
// state as Server-Sent Events (/events; /state.json: the newest event of each name), the newest camera image as JPEG (/frame.jpg) and the
// controls (POST /control/COMMAND?NAME=VALUE...), answered by the run that owns the server.
//
// It serves from its own threads and never blocks the trial: publish() and publishFrame() copy and
// return. A browser that goes away only ends its own event stream; a malformed request gets a 4xx
// that says what was wrong.

#include <functional>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

namespace speedy::engine {

// Where the server listens: "[ADDR:]PORT", the address 127.0.0.1 unless given (0.0.0.0 for every
// interface), the port 0..65535 (0: one the kernel picks; ViewServer::port() tells which).
struct ListenAddress {
  std::string host = "127.0.0.1";
  int port = 8080;
};
// Throws std::invalid_argument naming `flag` and the text when it is not [ADDR:]PORT.
ListenAddress parseListenAddress(const std::string& text, const std::string& flag);

// What a control answered: an HTTP status (200, or 4xx when the request was wrong or not allowed in
// this run) and a sentence for the page.
struct ControlReply {
  int status = 200;
  std::string message;
};
// One control request: the command (the path's last part) and the query's parameters. May be called
// from several server threads at once.
using ControlHandler = std::function<ControlReply(
    const std::string& command, const std::map<std::string, std::string>& params)>;

class ViewServer {
 public:
  // Binds `address` and starts serving. `scene` is the page's static description (the run's mode,
  // the map, the sonar mounts, the camera's floor footprint, the state names: viewScene()).
  // Throws std::runtime_error naming the address when it cannot be bound.
  ViewServer(const ListenAddress& address, nlohmann::json scene, ControlHandler control);
  ~ViewServer();  // stops serving and ends every event stream
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const;
  std::string url() const;  // http://HOST:PORT/

  // Sends `data` to every open event stream as an SSE event named `event` ("cycle", "control",
  // "trial"). A stream that connects later first gets the last kHistoryEvents events.
  static constexpr std::size_t kHistoryEvents = 1200;
  void publish(const std::string& event, const nlohmann::json& data);
  // Forgets the history (a new trial starts): later streams begin with what comes next.
  void clearHistory();
  // The newest camera image (8-bit BGR; copied), served as /frame.jpg.
  void publishFrame(const cv::Mat& image_bgr);

  // A replay's frames: /frame.jpg?i=N serves frame_at(N) (an empty image: 404) instead of the
  // newest one. Call before the page can ask.
  void setFrameSource(std::function<cv::Mat(int index)> frame_at);

  // How many event streams are open now (for tests and the log).
  int openStreams() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The page, as compiled into the binary.
const std::string& viewPageHtml();

}  // namespace speedy::engine

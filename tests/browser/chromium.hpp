#pragma once
// Headless Chromium driven over the DevTools protocol on a pipe (--remote-debugging-pipe:
// commands go in on the child's fd 3, replies and events come out on fd 4, each message a JSON
// text ended by a NUL byte). No port, no network, no extra packages.

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

namespace footfall::test {

inline std::string chromiumPath() {
  if (const char* env = std::getenv("FOOTFALL_CHROMIUM"); env && *env) return env;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (::access(p, X_OK) == 0) return p;
  return {};
}

class Chromium {
 public:
  using Json = nlohmann::json;

  /// Console errors, uncaught exceptions, error log entries and non-local requests seen so far.
  std::vector<std::string> problems;

  Chromium(const std::string& executable, const std::filesystem::path& user_data_dir, const std::filesystem::path& log_file) {
    int to_child[2], from_child[2];
    if (::pipe(to_child) != 0 || ::pipe(from_child) != 0) throw std::runtime_error("pipe() failed");
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork() failed");
    if (pid_ == 0) {
      // Child: fd 3 = commands in, fd 4 = replies out.
      const int in = ::dup(to_child[0]), out = ::dup(from_child[1]);
      ::dup2(in, 3);
      ::dup2(out, 4);
      const int log = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log >= 0) {
        ::dup2(log, 1);
        ::dup2(log, 2);
      }
      for (int fd = 5; fd < 1024; ++fd) ::close(fd);
      const std::string user_data = "--user-data-dir=" + user_data_dir.string();
      std::vector<const char*> argv = {executable.c_str(),
                                       "--headless",
                                       "--no-sandbox",
                                       "--disable-gpu",
                                       // Software WebGL (SwiftShader) must be asked for explicitly.
                                       "--enable-unsafe-swiftshader",
                                       "--use-angle=swiftshader",
                                       "--disable-background-networking",
                                       "--disable-component-update",
                                       "--disable-sync",
                                       "--disable-default-apps",
                                       "--disable-extensions",
                                       "--no-first-run",
                                       "--no-default-browser-check",
                                       "--mute-audio",
                                       // Containers often have a tiny /dev/shm.
                                       "--disable-dev-shm-usage",
                                       "--remote-debugging-pipe",
                                       "--window-size=1280,800",
                                       user_data.c_str(),
                                       "about:blank",
                                       nullptr};
      ::execv(executable.c_str(), const_cast<char* const*>(argv.data()));
      ::_exit(127);
    }
    ::close(to_child[0]);
    ::close(from_child[1]);
    write_fd_ = to_child[1];
    read_fd_ = from_child[0];
    ::signal(SIGPIPE, SIG_IGN);
  }

  Chromium(const Chromium&) = delete;
  Chromium& operator=(const Chromium&) = delete;

  ~Chromium() {
    if (pid_ > 0) {
      try {
        send("Browser.close", Json::object(), "", 5.0);
      } catch (...) {
      }
      for (int i = 0; i < 50; ++i) {
        if (::waitpid(pid_, nullptr, WNOHANG) == pid_) {
          pid_ = -1;
          break;
        }
        ::usleep(100000);
      }
      if (pid_ > 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
      }
    }
    if (write_fd_ >= 0) ::close(write_fd_);
    if (read_fd_ >= 0) ::close(read_fd_);
  }

  /// Sends a command and waits for its reply; throws on timeout or a protocol error.
  Json send(const std::string& method, const Json& params = Json::object(), const std::string& session = "",
            double timeout_s = 30.0) {
    const int id = ++next_id_;
    Json msg = {{"id", id}, {"method", method}, {"params", params}};
    if (!session.empty()) msg["sessionId"] = session;
    const std::string text = msg.dump() + std::string(1, '\0');
    for (std::size_t done = 0; done < text.size();) {
      const ssize_t n = ::write(write_fd_, text.data() + done, text.size() - done);
      if (n <= 0) throw std::runtime_error("chromium closed its command pipe (" + method + ")");
      done += static_cast<std::size_t>(n);
    }
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s));
    while (true) {
      const auto reply = next(deadline);
      if (!reply) throw std::runtime_error("no reply from chromium to " + method + " within the timeout");
      if (reply->value("id", -1) == id) {
        if (reply->contains("error")) throw std::runtime_error(method + " failed: " + reply->at("error").dump());
        return reply->value("result", Json::object());
      }
    }
  }

  /// Waits for an event by name (events seen earlier while waiting for replies count too).
  bool waitForEvent(const std::string& method, double timeout_s) {
    for (auto it = events_.begin(); it != events_.end(); ++it)
      if (*it == method) {
        events_.erase(it);
        return true;
      }
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s));
    while (true) {
      const auto msg = next(deadline);
      if (!msg) return false;
      if (msg->value("method", "") == method) {
        events_.pop_back();
        return true;
      }
    }
  }

 private:
  // Next complete message (and records the problems it reports); nullopt at the deadline.
  std::optional<Json> next(std::chrono::steady_clock::time_point deadline) {
    while (true) {
      const auto end = buffer_.find('\0');
      if (end != std::string::npos) {
        Json msg = Json::parse(buffer_.substr(0, end), nullptr, false);
        buffer_.erase(0, end + 1);
        if (msg.is_discarded()) continue;
        record(msg);
        return msg;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) return std::nullopt;
      pollfd p{read_fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
      if (r < 0) return std::nullopt;
      if (r == 0) continue;
      char chunk[65536];
      const ssize_t n = ::read(read_fd_, chunk, sizeof chunk);
      if (n <= 0) throw std::runtime_error("chromium exited (see its log)");
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  void record(const Json& msg) {
    const std::string method = msg.value("method", "");
    if (method.empty()) return;
    events_.push_back(method);
    const Json& p = msg.contains("params") ? msg["params"] : Json::object();
    if (method == "Runtime.consoleAPICalled" && (p.value("type", "") == "error" || p.value("type", "") == "assert")) {
      problems.push_back("console." + p.value("type", "") + ": " + p.value("args", Json::array()).dump());
    } else if (method == "Runtime.exceptionThrown") {
      problems.push_back("exception: " + p.value("exceptionDetails", Json::object()).dump());
    } else if (method == "Log.entryAdded" && p.contains("entry") && p["entry"].value("level", "") == "error") {
      problems.push_back("log error: " + p["entry"].value("text", "") + " " + p["entry"].value("url", ""));
    } else if (method == "Network.requestWillBeSent" && p.contains("request")) {
      const std::string url = p["request"].value("url", "");
      if (url.rfind("file:", 0) != 0 && url.rfind("data:", 0) != 0 && url.rfind("about:", 0) != 0)
        problems.push_back("network request: " + url);
    }
  }

  pid_t pid_ = -1;
  int write_fd_ = -1, read_fd_ = -1;
  int next_id_ = 0;
  std::string buffer_;
  std::vector<std::string> events_;
};

}  // namespace footfall::test

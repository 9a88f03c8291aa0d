#pragma once
// A report.html opened in headless Chromium the way a person opens it: navigate to the file,
// wait for the load event and for the viewer to say it is ready, then evaluate scripts and take
// screenshots. Shared by the browser test and the report_probe tool.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "browser/chromium.hpp"

namespace footfall::test {

inline std::vector<std::uint8_t> fromBase64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<std::uint8_t> out;
  unsigned acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;
    acc = (acc << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

class ReportPage {
 public:
  using Json = nlohmann::json;

  ReportPage(const std::filesystem::path& dir, const std::filesystem::path& html)
      : browser_(chromiumPath(), dir / "profile", dir / "chromium.log") {
    const Json target = browser_.send("Target.createTarget", {{"url", "about:blank"}});
    session_ = browser_.send("Target.attachToTarget", {{"targetId", target.at("targetId")}, {"flatten", true}}).at("sessionId");
    for (const char* domain : {"Runtime.enable", "Log.enable", "Page.enable", "Network.enable"}) browser_.send(domain, {}, session_);
    browser_.send("Emulation.setDeviceMetricsOverride",
                  {{"width", 1280}, {"height", 800}, {"deviceScaleFactor", 1}, {"mobile", false}}, session_);
    const auto t0 = std::chrono::steady_clock::now();
    browser_.send("Page.navigate", {{"url", "file://" + html.string()}}, session_);
    loaded_ = browser_.waitForEvent("Page.loadEventFired", 60.0);
    // The viewer sets window.footfallViewer.ready once the scene is built and drawn.
    for (int i = 0; i < 600 && !(ready_ = evaluate("!!(window.footfallViewer && window.footfallViewer.ready)").get<bool>()); ++i)
      ::usleep(100000);
    open_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  bool loaded() const { return loaded_; }
  bool ready() const { return ready_; }
  double openSeconds() const { return open_s_; }
  const std::vector<std::string>& problems() const { return browser_.problems; }

  Json evaluate(const std::string& expression) {
    const Json r = browser_.send("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}}, session_);
    if (r.contains("exceptionDetails")) throw std::runtime_error("page script failed: " + r.at("exceptionDetails").dump());
    return r.at("result").value("value", Json());
  }

  /// The page as a PNG file's bytes.
  std::vector<std::uint8_t> screenshotPng() {
    const Json r = browser_.send("Page.captureScreenshot", {{"format", "png"}}, session_);
    return fromBase64(r.at("data").get<std::string>());
  }

  cv::Mat screenshot() { return cv::imdecode(screenshotPng(), cv::IMREAD_COLOR); }

 private:
  Chromium browser_;
  std::string session_;
  bool loaded_ = false;
  bool ready_ = false;
  double open_s_ = 0.0;
};

}  // namespace footfall::test

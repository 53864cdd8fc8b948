#pragma once
// --serve HOST:PORT: a web page that shows the run as it learns (docs/live.md). The learning thread
// publishes one small record a step (the recorded predictions, the scaled readings, the step time and the
// RMS TD error per timescale) into a ring of the last five minutes; it only ever try_locks, and keeps what
// it could not publish for the next step, so a reader never makes it wait. cpp-httplib (Debian's
// libcpp-httplib-dev) serves the page, Chart.js (libjs-chart.js) from its Debian path, the history as
// JSON and new records as Server-Sent Events, from its own threads.

#include <httplib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <deque>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "main_hooks.hpp"  // web_files
#include "run_report.hpp"

namespace critterbot_nexting {

/// One step as the view shows it.
struct view_record {
  long step = 0;
  float step_us = 0;
  std::vector<float> predictions;  // recorded_gvfs() order
  std::vector<float> scaled;       // the 53 readings as the coder scaled them
  std::array<float, 4> td_rms{};   // RMS TD error of the sensor GVFs at each timescale
  long chosen_gvf = -1;            // the GVF the page asked for (any of the Horde's), and its prediction
  float chosen = 0;
};

/// The records of the last `capacity` steps. publish() never waits: if a reader holds the lock, the
/// record waits in `pending` for the next step (at most `capacity` of them).
class view_ring {
 public:
  explicit view_ring(std::size_t capacity) : capacity_(capacity) {}

  void publish(view_record r) {
    pending_.push_back(std::move(r));
    if (pending_.size() > capacity_) pending_.pop_front();
    std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
    if (!lock.owns_lock()) {
      ++deferred_;
      return;
    }
    for (auto& p : pending_) records_.push_back(std::move(p));
    pending_.clear();
    while (records_.size() > capacity_) records_.pop_front();
  }

  /// The records after step `after` (all with after < 0), at most `most` of the newest.
  std::vector<view_record> since(long after, std::size_t most) const {
    std::lock_guard<std::mutex> lock(busy_);
    std::vector<view_record> out;
    for (auto it = records_.rbegin(); it != records_.rend() && it->step > after && out.size() < most; ++it)
      out.push_back(*it);
    return {out.rbegin(), out.rend()};
  }
  /// How many publishes found the lock taken (each was kept for the next).
  std::uint64_t deferred() const { return deferred_; }

 private:
  std::size_t capacity_;
  std::deque<view_record> pending_;  // the learning thread's alone
  std::deque<view_record> records_;
  mutable std::mutex busy_;
  std::uint64_t deferred_ = 0;
};

inline nlohmann::json to_json(const std::vector<view_record>& records) {
  nlohmann::json out = nlohmann::json::array();
  for (const view_record& r : records)
    out.push_back({{"step", r.step}, {"step_us", r.step_us}, {"v", r.predictions}, {"x", r.scaled}, {"td_rms", r.td_rms},
                   {"chosen_gvf", r.chosen_gvf}, {"chosen", r.chosen}});
  return out;
}

/// The HTTP side: started with the run, stopped with it.
class live_view {
 public:
  /// host:port to listen on; what the page needs to know of the run.
  /// targets: the feature targets of the paper's Horde, which name its feature GVFs.
  live_view(std::string host, int port, std::string run_name, const std::vector<std::size_t>& targets,
            const web_files& files = {})
      : host_(std::move(host)), port_(port), ring_(3000) {
    meta_["run"] = std::move(run_name);
    meta_["budget_ms"] = 100;
    for (std::size_t gvf : recorded_gvfs()) meta_["gvfs"].push_back(gvf_name(gvf));
    // Every GVF of the Horde by name, in its order: the sensors', the features', the power GVF.
    for (std::size_t s = 0; s < cb::sensor_count; ++s)
      for (std::size_t k = 0; k < cb::paper_gammas.size(); ++k) all_names_.push_back(gvf_name(cb::sensor_gvf(s, k)));
    for (std::size_t f = 0; f < targets.size(); ++f)
      for (std::size_t k = 0; k < cb::paper_gammas.size(); ++k) {
        std::ostringstream name;
        name << "feature " << targets[f] << " gamma=" << cb::paper_gammas[k];
        all_names_.push_back(name.str());
      }
    all_names_.push_back(gvf_name(cb::power_gvf));
    meta_["all_gvfs"] = all_names_;
    for (const auto& s : cb::sensors()) meta_["sensors"].push_back(std::string(s.name));
    for (double g : cb::paper_gammas) meta_["gammas"].push_back(g);
    page_ = read_file(files.page);
    chart_js_ = read_file(files.chart_js);
  }

  /// Starts serving; throws runtime_error naming the address if it cannot listen there.
  void start() {
    server_.Get("/", [this](const httplib::Request&, httplib::Response& res) { res.set_content(page_, "text/html"); });
    server_.Get("/chart.js", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(chart_js_, "application/javascript");
    });
    server_.Get("/meta.json", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(meta_.dump(), "application/json");
    });
    server_.Get("/data.json", [this](const httplib::Request& req, httplib::Response& res) {
      long after = -1;
      if (req.has_param("since")) {
        const std::string text = req.get_param_value("since");
        char* end = nullptr;
        after = std::strtol(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0') {
          res.status = 400;
          res.set_content("since must be a step number, got '" + text + "'", "text/plain");
          return;
        }
      }
      res.set_content(to_json(ring_.since(after, 3000)).dump(), "application/json");
    });
    server_.Get("/select", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string name = req.get_param_value("gvf");
      const auto it = std::find(all_names_.begin(), all_names_.end(), name);
      if (it == all_names_.end()) {
        res.status = 404;
        res.set_content("no GVF named '" + name + "'", "text/plain");
        return;
      }
      selected_ = static_cast<long>(it - all_names_.begin());
      res.set_content(std::to_string(selected_.load()), "text/plain");
    });
    server_.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-cache");
      auto last = std::make_shared<long>(-1);
      res.set_chunked_content_provider("text/event-stream", [this, last](std::size_t, httplib::DataSink& sink) {
        if (stopping_) return false;
        const auto records = ring_.since(*last, 50);  // a fast run sends its newest 50 records a tick
        if (!records.empty()) {
          *last = records.back().step;
          const std::string message = "data: " + to_json(records).dump() + "\n\n";
          if (!sink.write(message.data(), message.size())) return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        return !stopping_.load();
      });
    });
    // cpp-httplib's default sets SO_REUSEPORT, with which a second run could bind the same port and take
    // half the requests: SO_REUSEADDR alone refuses a port that any process listens on.
    server_.set_socket_options([](socket_t sock) {
      const int yes = 1;
      ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    if (!server_.bind_to_port(host_.c_str(), port_))
      throw std::runtime_error("--serve: cannot listen on " + host_ + ":" + std::to_string(port_));
    thread_ = std::thread([this] { server_.listen_after_bind(); });
  }

  /// The learning thread's one call per step (never waits).
  void publish(view_record r) { ring_.publish(std::move(r)); }

  void stop() {
    stopping_ = true;
    server_.stop();
    if (thread_.joinable()) thread_.join();
  }
  ~live_view() { stop(); }

  std::uint64_t deferred() const { return ring_.deferred(); }
  /// The GVF the page asked for (-1: none yet); the learning thread records its prediction.
  long selected() const { return selected_.load(std::memory_order_relaxed); }

 private:
  static std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("--serve: cannot read " + path + " (the page or Chart.js, libjs-chart.js)");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::string host_;
  int port_;
  view_ring ring_;
  nlohmann::json meta_;
  std::string page_, chart_js_;
  httplib::Server server_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::vector<std::string> all_names_;
  std::atomic<long> selected_{-1};
};

}  // namespace critterbot_nexting

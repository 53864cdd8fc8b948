#pragma once
// A client's connection to a Critterbot (or to pen_server) over the Disco protocol, as RLPark's
// CritterbotConnection makes it: connect, read the CritterStateDrops the robot streams, send a
// CritterControlDrop when driving. Faults are normal on a robot, so none of them ends the link:
//   - the robot goes away, or sends nothing for receive_timeout: the link reconnects with back-off
//     (doubling from backoff_first to backoff_most) and counts the reconnection and the time without data;
//   - a drop of another name is skipped, one of the right name and the wrong size skipped and counted;
//   - bytes that cannot be a Disco frame (the stream lost its framing) drop the connection, counted, and
//     the link reconnects.
// next_state gives up, returning false, only after give_up_after without a state drop (refused, silent
// or garbled alike). That clock counts only the time the link itself spent on the robot: time in which
// this process was stopped (SIGSTOP) or busy elsewhere is not the robot's silence, so the bytes that
// came meanwhile are read before it can give up. Such a stall, over 100 ms between two state drops, is
// counted: binned on their arrival, the drops that queued during it arrive at once.

#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "nexting/critterbot/disco.hpp"
#include "nexting/critterbot/tcp.hpp"

namespace nexting::critterbot {

struct link_options {
  std::string host = "127.0.0.1";
  int port = disco::default_port;
  std::chrono::milliseconds connect_timeout{1000};
  std::chrono::milliseconds receive_timeout{1000};  ///< no state drop for this long: the robot is gone
  std::chrono::milliseconds backoff_first{100}, backoff_most{2000};
  std::chrono::milliseconds give_up_after{30000};  ///< without a state drop; RLPark's client tries for 30 s
  /// Asked while waiting (at least every receive_timeout and back-off): true makes next_state return false.
  std::function<bool()> stop_requested;
};

/// What the link met, for the run's summary.
struct link_counters {
  std::uint64_t states = 0;            ///< state drops decoded
  std::uint64_t connections = 0;       ///< successful connections (the first included)
  std::uint64_t failed_connects = 0;   ///< attempts refused or not answered
  std::uint64_t timeouts = 0;          ///< connections dropped because the robot went silent
  std::uint64_t closed_by_robot = 0;   ///< connections the robot closed
  std::uint64_t framing_errors = 0;    ///< connections dropped because the bytes lost their framing
  std::uint64_t bad_size_drops = 0;    ///< state or control drops of the wrong size, skipped
  std::uint64_t other_drops = 0;       ///< drops of another name, skipped
  std::uint64_t controls_sent = 0;
  double seconds_without_data = 0.0;   ///< between losing a connection and the next state drop, or the end
  std::uint64_t stalls = 0;            ///< times this process did not read for over 100 ms (stopped or busy)
  double seconds_stalled = 0.0;        ///< their time in all
  std::string last_fault;              ///< what the last fault was, in words
};

class robot_link {
 public:
  using clock = tcp::clock;

  explicit robot_link(link_options options) : options_(std::move(options)) {
    detail::require(options_.port >= 1 && options_.port <= 65535, "robot link: port ", options_.port,
                    " is not in [1, 65535]");
    detail::require(options_.receive_timeout.count() > 0 && options_.connect_timeout.count() > 0 &&
                        options_.backoff_first.count() > 0 && options_.backoff_most >= options_.backoff_first,
                    "robot link: the timeouts and back-off must be > 0, with backoff_most >= backoff_first");
  }

  /// Over this long without reading between two state drops, the process stalled.
  static constexpr std::chrono::milliseconds stall_threshold{100};

  /// The next state drop (and when it arrived), reconnecting as needed; false once give_up_after has
  /// passed without one (gave_up() then says so), or when stop_requested.
  bool next_state(disco::critter_state& out, clock::time_point& received_at) {
    const auto entered = clock::now();
    if (!state_at_) state_at_ = entered;  // the give-up clock starts with the first call
    if (returned_at_) away_ += entered - *returned_at_;  // the caller's time: not the robot's silence
    const auto stop = [&] { return options_.stop_requested && options_.stop_requested(); };
    const auto give_up = [&] { return clock::now() - *state_at_ - away_ >= options_.give_up_after; };
    for (;;) {
      if (stop()) return end(false);
      if (give_up()) return end(true);
      if (!socket_.open() && !connect_with_backoff([&] { return give_up() || stop(); }))
        return end(!stop());
      disco::frame f;
      try {
        if (reader_.next(f)) {
          if (f.name == disco::state_drop_name) {
            try {
              out = disco::decode_state(f.payload);
            } catch (const invalid_input& e) {
              ++counters_.bad_size_drops;
              counters_.last_fault = e.what();
              continue;
            }
            received_at = clock::now();
            if (lost_at_) {
              counters_.seconds_without_data += std::chrono::duration<double>(received_at - *lost_at_).count();
              lost_at_.reset();
            }
            if (counters_.states > 0 && away_ > stall_threshold) {
              ++counters_.stalls;
              counters_.seconds_stalled += std::chrono::duration<double>(away_).count();
            }
            last_data_ = received_at;
            state_at_ = returned_at_ = received_at;
            away_ = clock::duration::zero();
            ++counters_.states;
            return true;
          }
          ++counters_.other_drops;
          continue;
        }
      } catch (const invalid_input& e) {  // the stream lost its framing
        ++counters_.framing_errors;
        drop(e.what());
        continue;
      }
      try {
        buffer_.clear();
        const auto before = clock::now();
        const auto deadline = std::min(last_data_ + options_.receive_timeout, before + std::chrono::milliseconds(100));
        const std::size_t n = tcp::receive_some(socket_, buffer_, 65536, deadline);
        overran(before, std::max(deadline - before, clock::duration::zero()));
        if (n > 0) {
          reader_.feed(buffer_.data(), n);
        } else if (clock::now() >= last_data_ + options_.receive_timeout) {
          ++counters_.timeouts;
          drop("no state drop for " + std::to_string(options_.receive_timeout.count()) + " ms");
        }
      } catch (const tcp::link_error& e) {
        ++counters_.closed_by_robot;
        drop(e.what());
      }
    }
  }

  /// Sends an action; false (counted as a fault) when there is no connection or the robot does not take it.
  bool send(const disco::critter_control& c) {
    if (!socket_.open()) return false;
    try {
      tcp::send_all(socket_, disco::encode_control(c), clock::now() + options_.receive_timeout);
      ++counters_.controls_sent;
      return true;
    } catch (const tcp::link_error& e) {
      ++counters_.closed_by_robot;
      drop(e.what());
      return false;
    }
  }

  /// A new connection was made since the last call (the robot's time may have started again).
  bool reconnected() { return std::exchange(reconnected_, false); }
  bool connected() const { return socket_.open(); }
  /// The last next_state returned false because give_up_after passed (the robot was lost), not on a stop.
  bool gave_up() const { return gave_up_; }
  const link_counters& counters() const { return counters_; }
  const link_options& options() const { return options_; }

 private:
  template <class GiveUp>
  bool connect_with_backoff(GiveUp&& give_up) {
    auto wait = options_.backoff_first;
    for (;;) {
      const auto before = clock::now();
      try {
        socket_ = tcp::connect_to(options_.host, options_.port, options_.connect_timeout);
        reader_.clear();
        ++counters_.connections;
        reconnected_ = true;
        last_data_ = clock::now();
        return true;
      } catch (const tcp::link_error& e) {
        ++counters_.failed_connects;
        counters_.last_fault = e.what();
      }
      overran(before, options_.connect_timeout);
      for (auto slept = std::chrono::milliseconds(0); slept < wait && !give_up(); slept += std::chrono::milliseconds(50)) {
        const auto asleep = clock::now();
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        overran(asleep, std::chrono::milliseconds(50));
      }
      if (give_up()) return false;
      wait = std::min(options_.backoff_most, wait * 2);
    }
  }

  /// A wait that took longer than asked: the process was stopped or not scheduled meanwhile.
  void overran(clock::time_point began, clock::duration asked) {
    const auto took = clock::now() - began;
    if (took > asked) away_ += took - asked;
  }

  /// Ends a next_state without a drop: the time since the data stopped is without data, up to now.
  bool end(bool gave_up) {
    gave_up_ = gave_up;
    const auto now = clock::now();
    if (lost_at_ || gave_up) {
      const auto from = lost_at_ ? *lost_at_ : *state_at_;
      counters_.seconds_without_data += std::chrono::duration<double>(now - from).count();
      lost_at_ = now;  // a later call counts on from here
    }
    returned_at_ = now;
    return false;
  }

  void drop(const std::string& why) {
    socket_.close();
    reader_.clear();
    counters_.last_fault = why;
    if (!lost_at_) lost_at_ = clock::now();
  }

  link_options options_;
  tcp::socket_handle socket_;
  disco::frame_reader reader_;
  std::string buffer_;
  link_counters counters_;
  bool reconnected_ = false, gave_up_ = false;
  clock::time_point last_data_{};
  std::optional<clock::time_point> lost_at_;  // when the data stopped
  std::optional<clock::time_point> state_at_, returned_at_;  // the last state drop (or first call); the last return
  clock::duration away_{};  // since state_at_, the time the link was not waiting on the robot
};

}  // namespace nexting::critterbot

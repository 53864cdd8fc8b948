// The live link's faults, each against a scripted robot on 127.0.0.1 (a thread with a listening socket):
// bad drops skipped and counted, a stream that loses its framing, a silent robot, a robot that goes away
// and comes back, one that never answers; and an action sent. Every wait is bounded by short timeouts.
#include "nexting/critterbot/robot_link.hpp"

#include <catch2/catch.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <chrono>
#include <functional>
#include <poll.h>
#include <thread>

#include "nexting/critterbot/live_resampler.hpp"
#include "nexting/critterbot/live_stream.hpp"

namespace cb = nexting::critterbot;
namespace disco = cb::disco;
namespace tcp = cb::tcp;
using namespace std::chrono_literals;

namespace {

disco::critter_state state_number(int k) {
  disco::critter_state s;
  s.light[0] = k;
  s.time_seconds = k;
  return s;
}

/// Accepts one client within 5 s; throws otherwise (the robot's script then ends with that error).
tcp::socket_handle accept_one(const tcp::socket_handle& listener) {
  pollfd p{listener.fd(), POLLIN, 0};
  if (::poll(&p, 1, 5000) != 1) throw std::runtime_error("the robot saw no client within 5 s");
  tcp::socket_handle c = tcp::accept_now(listener);
  if (!c.open()) throw std::runtime_error("the robot could not accept its client");
  return c;
}

void send(const tcp::socket_handle& c, const std::string& bytes) {
  tcp::send_all(c, bytes, tcp::clock::now() + 2s);
}

/// A robot whose script runs in a thread (Catch2's checks stay in the test's thread: the script's failure
/// is kept in `error`), over a listener on a free port; joined by join() or when it goes.
struct scripted_robot {
  tcp::socket_handle listener = tcp::listen_on("127.0.0.1", 0);
  int port = tcp::bound_port(listener);
  std::string error;
  std::thread thread;
  explicit scripted_robot(std::function<void(scripted_robot&)> script)
      : thread([this, script] {
          try {
            script(*this);
          } catch (const std::exception& e) {
            error = e.what();
          }
        }) {}
  /// Waits for the script; its error, if any, fails the test.
  void join() {
    if (thread.joinable()) thread.join();
    CHECK(error.empty());
  }
  ~scripted_robot() {
    if (thread.joinable()) thread.join();
  }
};

cb::link_options fast_link(int port) {
  cb::link_options o;
  o.port = port;
  o.connect_timeout = 200ms;
  o.receive_timeout = 300ms;
  o.backoff_first = 20ms;
  o.backoff_most = 100ms;
  o.give_up_after = 2s;
  return o;
}

}  // namespace

TEST_CASE("a link skips drops of another name or the wrong size, and reconnects when the framing is lost",
          "[live]") {
  scripted_robot robot([](scripted_robot& r) {
    tcp::socket_handle c = accept_one(r.listener);
    send(c, disco::encode_state(state_number(1)));
    send(c, disco::encode_frame("FftAudioDrop", std::string(72, '\1')));
    send(c, disco::encode_frame(disco::state_drop_name, std::string(368, '\0')));  // short
    send(c, disco::encode_frame(disco::state_drop_name, std::string(376, '\0')));  // long
    const std::string two = disco::encode_state(state_number(2));
    send(c, two.substr(0, 100));  // in two pieces
    std::this_thread::sleep_for(20ms);
    send(c, two.substr(100));
    send(c, std::string("\0\0\0\0garbage", 11));  // a name length of 0: the framing is lost
    tcp::socket_handle again = accept_one(r.listener);
    send(again, disco::encode_state(state_number(3)));
    std::this_thread::sleep_for(200ms);
  });
  cb::robot_link link(fast_link(robot.port));
  disco::critter_state s;
  cb::robot_link::clock::time_point at;
  for (int k = 1; k <= 3; ++k) {
    REQUIRE(link.next_state(s, at));
    CHECK(s == state_number(k));
  }
  const cb::link_counters& c = link.counters();
  CHECK(c.states == 3);
  CHECK(c.other_drops == 1);
  CHECK(c.bad_size_drops == 2);
  CHECK(c.framing_errors == 1);
  CHECK(c.connections == 2);
  CHECK_THAT(c.last_fault, Catch::Contains("name length is 0"));
  robot.join();
}

TEST_CASE("a silent robot is a timeout, and one that goes away and comes back is reconnected", "[live]") {
  int port = 0;
  {
    tcp::socket_handle probe = tcp::listen_on("127.0.0.1", 0);
    port = tcp::bound_port(probe);
  }
  std::string robot_error;
  std::thread robot([port, &robot_error] {
    try {
    {
      tcp::socket_handle listener = tcp::listen_on("127.0.0.1", port);
      tcp::socket_handle c = accept_one(listener);
      send(c, disco::encode_state(state_number(1)));
      std::this_thread::sleep_for(400ms);  // silent for longer than the receive timeout
      tcp::socket_handle again = accept_one(listener);
      send(again, disco::encode_state(state_number(2)));
      // The robot goes away: its listener first, then the connection. Closed the other way round, the link's
      // reconnection could land in the listener's backlog just before it closed, which the link would then
      // count as a second connection closed by the robot (it did on a loaded machine).
      listener.close();
    }
    std::this_thread::sleep_for(300ms);
    tcp::socket_handle listener = tcp::listen_on("127.0.0.1", port);  // and comes back
    tcp::socket_handle c = accept_one(listener);
    send(c, disco::encode_state(state_number(3)));
    std::this_thread::sleep_for(200ms);
    } catch (const std::exception& e) {
      robot_error = e.what();
    }
  });
  cb::robot_link link(fast_link(port));
  disco::critter_state s;
  cb::robot_link::clock::time_point at;
  for (int k = 1; k <= 3; ++k) {
    REQUIRE(link.next_state(s, at));
    CHECK(s == state_number(k));
  }
  robot.join();
  CHECK(robot_error.empty());
  const cb::link_counters& c = link.counters();
  CHECK(c.timeouts == 1);
  CHECK(c.closed_by_robot == 1);
  CHECK(c.connections == 3);
  CHECK(c.failed_connects >= 1);  // refused while the robot was away
  CHECK(c.seconds_without_data > 0.25);
}

TEST_CASE("a robot that is never there makes the link give up after give_up_after, or when asked to stop",
          "[live]") {
  int port = 0;
  {
    tcp::socket_handle probe = tcp::listen_on("127.0.0.1", 0);
    port = tcp::bound_port(probe);
  }
  cb::link_options o = fast_link(port);
  o.give_up_after = 300ms;
  cb::robot_link link(o);
  disco::critter_state s;
  cb::robot_link::clock::time_point at;
  const auto start = cb::robot_link::clock::now();
  CHECK_FALSE(link.next_state(s, at));
  CHECK(cb::robot_link::clock::now() - start < 2s);
  CHECK(link.counters().failed_connects >= 2);
  CHECK(link.gave_up());
  CHECK(link.counters().seconds_without_data >= 0.25);  // all of it, though no data ever came

  std::atomic<bool> stop{false};
  o.give_up_after = 60s;
  o.stop_requested = [&stop] { return stop.load(); };
  cb::robot_link stopped(o);
  std::thread asker([&stop] {
    std::this_thread::sleep_for(200ms);
    stop = true;
  });
  CHECK_FALSE(stopped.next_state(s, at));
  asker.join();
  CHECK_FALSE(stopped.gave_up());  // stopped, not lost
  CHECK_THROWS_WITH(cb::robot_link([] { cb::link_options bad; bad.port = 0; return bad; }()),
                    Catch::Contains("port 0"));
}

TEST_CASE("a stalled caller reads the drops that came meanwhile before giving up, and the stall is counted; "
          "a link that gives up counts its time without data", "[live]") {
  std::atomic<bool> done{false};
  scripted_robot robot([&done](scripted_robot& r) {
    tcp::socket_handle c = accept_one(r.listener);
    send(c, disco::encode_state(state_number(1)));
    std::this_thread::sleep_for(100ms);
    send(c, disco::encode_state(state_number(2)));  // while the caller is stalled
    send(c, disco::encode_state(state_number(3)));
    // Then silent, connected (and its listener open), until the test is done (at most 10 s, if it failed).
    for (int k = 0; k < 1000 && !done; ++k) std::this_thread::sleep_for(10ms);
  });
  cb::link_options o = fast_link(robot.port);
  o.give_up_after = 800ms;
  cb::robot_link link(o);
  disco::critter_state s;
  cb::robot_link::clock::time_point at;
  REQUIRE(link.next_state(s, at));
  CHECK(s == state_number(1));
  std::this_thread::sleep_for(1200ms);  // stalled, as by SIGSTOP, for longer than give_up_after
  REQUIRE(link.next_state(s, at));
  CHECK(s == state_number(2));
  REQUIRE(link.next_state(s, at));
  CHECK(s == state_number(3));
  CHECK(link.counters().stalls == 1);
  CHECK(link.counters().seconds_stalled >= 1.1);
  CHECK(link.counters().seconds_without_data == 0);
  // Then the robot is silent: timed out after 300 ms, reconnected, silent again, given up after 800 ms.
  const auto quiet = cb::robot_link::clock::now();
  CHECK_FALSE(link.next_state(s, at));
  const double waited = std::chrono::duration<double>(cb::robot_link::clock::now() - quiet).count();
  done = true;
  robot.join();
  CHECK(link.gave_up());
  CHECK(waited >= 0.75);
  CHECK(link.counters().timeouts >= 1);
  // From the first timeout (300 ms after state 3) to giving up: counted though no data came back.
  CHECK(link.counters().seconds_without_data >= 0.4);
  CHECK(link.counters().seconds_without_data <= waited);
  CHECK(link.counters().stalls == 1);
}

TEST_CASE("a link sends CritterControlDrops that the robot decodes", "[live]") {
  disco::critter_control sent;
  sent.command = {12, -7, 3};
  sent.led = static_cast<std::int32_t>(disco::led_mode::custom);
  sent.colours[5] = {1, 2, 3};
  disco::critter_control received;
  scripted_robot robot([&received](scripted_robot& r) {
    tcp::socket_handle c = accept_one(r.listener);
    send(c, disco::encode_state(state_number(1)));
    disco::frame_reader reader;
    disco::frame f;
    std::string bytes;
    const auto deadline = tcp::clock::now() + 3s;
    while (!reader.next(f) && tcp::clock::now() < deadline) {
      bytes.clear();
      if (tcp::receive_some(c, bytes, 4096, tcp::clock::now() + 100ms) > 0) reader.feed(bytes.data(), bytes.size());
    }
    if (f.name != disco::control_drop_name) throw std::runtime_error("the robot got no control drop");
    received = disco::decode_control(f.payload);
  });
  cb::robot_link link(fast_link(robot.port));
  CHECK_FALSE(link.send(sent));  // not connected yet
  disco::critter_state s;
  cb::robot_link::clock::time_point at;
  REQUIRE(link.next_state(s, at));
  CHECK(link.send(sent));
  robot.join();
  CHECK(received == sent);
  CHECK(link.counters().controls_sent == 1);
}

TEST_CASE("the live resampler keeps the last observation of each 100 ms bin, as the log reader does", "[live]") {
  cb::live_resampler r;
  std::vector<Eigen::VectorXd> ready;
  const auto x = [](double v) { return Eigen::VectorXd::Constant(2, v); };
  for (int t = 0; t < 100; t += 10) r.add(t, x(t), ready);  // bin 0
  CHECK(ready.empty());
  r.add(100, x(100), ready);
  REQUIRE(ready.size() == 1);
  CHECK(ready[0][0] == 90);  // the last of bin 0
  r.add(350, x(350), ready);  // bins 2 and 3 had nothing: bin 1's value (100) is held over bin 2
  REQUIRE(ready.size() == 3);
  CHECK(ready[1][0] == 100);
  CHECK(ready[2][0] == 100);
  CHECK(r.empty_bins() == 1);
  r.add(2000, x(2000), ready);  // a gap over 1 s: a new grid, nothing held over it
  CHECK(ready.size() == 3);
  CHECK(r.restarts() == 1);
  r.add(1000, x(1000), ready);  // the clock went back (a restarted robot): a new grid
  CHECK(r.restarts() == 2);
  r.add(1100, x(1100), ready);
  REQUIRE(ready.size() == 4);
  CHECK(ready[3][0] == 1000);
  Eigen::VectorXd part = x(1150);
  part[1] = std::nan("");  // a missing value: the bin's last non-missing one is taken
  r.add(1150, part, ready);
  r.add(1210, x(1210), ready);
  REQUIRE(ready.size() == 5);
  CHECK(ready[4][0] == 1150);
  CHECK(ready[4][1] == 1100);
  CHECK_THROWS_WITH(r.add(1220, x(0).head(1), ready), Catch::Contains("1 values, expected 2"));
  CHECK_THROWS_WITH(r.add(std::nan(""), x(0), ready), Catch::Contains("not finite"));
  CHECK_THROWS_WITH(cb::live_resampler(50), Catch::Contains("at least 100"));
}

TEST_CASE("a live stream takes -1 as missing where a sensor cannot be negative, and skips samples until every "
          "sensor has had a reading", "[live]") {
  // On the drops' clock: IRDistance0 (never negative) is -1 = missing in bin 0 and at 200 ms; RotationVel
  // (which may be negative) reads -1.
  const auto drop = [](int ms, int ir0, int rotation) {
    disco::critter_state s;
    s.time_seconds = ms / 1000;
    s.time_microseconds = (ms % 1000) * 1000;
    s.ir_distance[0] = ir0;
    s.rotation_velocity = rotation;
    return s;
  };
  scripted_robot robot([&](scripted_robot& r) {
    tcp::socket_handle c = accept_one(r.listener);
    for (int ms = 0; ms <= 50; ms += 10) send(c, disco::encode_state(drop(ms, -1, -1)));  // bin 0: no IRDistance0
    send(c, disco::encode_state(drop(100, 7, 3)));
    send(c, disco::encode_state(drop(200, -1, -1)));  // bin 2: IRDistance0 held at 7
    send(c, disco::encode_state(drop(300, 7, 0)));
  });
  cb::link_options o = fast_link(robot.port);
  o.give_up_after = 300ms;
  cb::live_stream stream(o, cb::robot_clock::drop);
  cb::live_stream::sample s;
  const auto ir0 = static_cast<Eigen::Index>(cb::index::ir_distance),
             rotation = static_cast<Eigen::Index>(cb::index::rotational_velocity);
  REQUIRE(stream.next(s));  // bin 1: bin 0 is skipped
  CHECK(s.sensors.allFinite());
  CHECK(s.sensors[ir0] == 7);
  CHECK(s.sensors[rotation] == 3);
  REQUIRE(stream.next(s));
  CHECK(s.sensors[ir0] == 7);
  CHECK(s.sensors[rotation] == -1);
  const auto& labels = disco::state_labels();
  const auto label = std::find(labels.begin(), labels.end(), "IRDistance0") - labels.begin();
  CHECK(s.fields[static_cast<std::size_t>(label)] == -1);  // the fields stay the drop's own
  CHECK_FALSE(stream.next(s));  // the robot went away and stayed away
  CHECK(stream.incomplete_samples() == 1);
  CHECK(stream.missing_readings() == 7);
  robot.join();
}

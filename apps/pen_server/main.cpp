// pen_server: the pen simulator served as a Critterbot, over the robot's Disco protocol (docs/live.md).
//
// It listens on 127.0.0.1:2330 (--host, --port) and, like the robot, streams a CritterStateDrop of its
// readings to every connected client every 10 ms (100 Hz), without a handshake. The simulator itself
// steps every 100 ms (its time step): with the wheel commands of the last CritterControlDrop a client sent
// during that step, or, without one, its own wall-following policy, as the robot's on-board behaviour
// would. The drops carry the simulated time in their Time slot. With --wait-for-client the simulation
// begins when the first client connects, so that the client sees the stream of the in-process simulator
// with the same seed, from its first observation on; --speed runs it faster than the robot, for tests.
//
// A client that sends bytes that cannot be a Disco frame, or stops reading (takes no bytes for a second
// once its receive buffer is full), is disconnected and counted; the robot goes on. SIGINT or SIGTERM stops the server with a summary.

#include <poll.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <nexting/critterbot/disco.hpp>
#include <nexting/critterbot/pen_simulator.hpp>
#include <nexting/critterbot/tcp.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace cb = nexting::critterbot;
namespace disco = cb::disco;
namespace tcp = cb::tcp;
using clock_type = tcp::clock;

volatile std::sig_atomic_t stop_signal = 0;
extern "C" void on_stop(int signal) { stop_signal = signal; }

struct client {
  tcp::socket_handle socket;
  disco::frame_reader reader;
  std::uint64_t sent = 0, taken = 0;  // bytes sent, and acknowledged by the client
  clock_type::time_point took_at = clock_type::now();  // when it last took bytes, or had none waiting
};

/// A client that has taken none of the bytes waiting for it for a second has stopped reading (its
/// receive buffer is full): it is disconnected, so that its backlog does not grow without bound in the
/// kernel's send buffer (which grows to megabytes) while it is stopped.
bool stopped_reading(client& c, clock_type::time_point now) {
  const std::size_t waiting = tcp::unacknowledged_bytes(c.socket);
  const std::uint64_t taken = c.sent - std::min<std::uint64_t>(waiting, c.sent);
  if (waiting == 0 || taken > c.taken) {
    c.taken = taken;
    c.took_at = now;
    return false;
  }
  return now - c.took_at > std::chrono::seconds(1);
}

struct counters {
  std::uint64_t clients = 0, dropped_clients = 0, controls = 0, bad_controls = 0, other_drops = 0, states_sent = 0;
};

/// Reads what a client sent: the last control drop's commands into `command`. false: disconnect it.
bool read_client(client& c, std::optional<std::array<double, 3>>& command, counters& n, bool quiet) {
  std::string bytes;
  try {
    while (tcp::receive_some(c.socket, bytes, 65536, clock_type::now()) > 0) {
      c.reader.feed(bytes.data(), bytes.size());
      bytes.clear();
    }
    disco::frame f;
    while (c.reader.next(f)) {
      if (f.name != disco::control_drop_name) {
        ++n.other_drops;
        continue;
      }
      try {
        const disco::critter_control control = disco::decode_control(f.payload);
        if (control.mode == static_cast<std::int32_t>(disco::motor_mode::xytheta_space))
          throw nexting::invalid_input("disco: xytheta_space commands are not simulated; send wheel_space");
        std::array<double, 3> wheels{};
        for (std::size_t i = 0; i < 3; ++i) wheels[i] = std::clamp<double>(control.command[i], -25, 25);  // as RLPark
        command = wheels;
        ++n.controls;
      } catch (const nexting::invalid_input& e) {
        ++n.bad_controls;
        if (!quiet) std::fprintf(stderr, "pen_server: skipped a control drop: %s\n", e.what());
      }
    }
    return true;
  } catch (const std::exception& e) {  // closed, or the bytes lost their framing
    if (!quiet) std::fprintf(stderr, "pen_server: client gone: %s\n", e.what());
    return false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The pen simulator served as a Critterbot over the Disco protocol: a CritterStateDrop every "
               "10 ms to each client, CritterControlDrop commands applied at the simulator's 100 ms steps."};
  std::string host = "127.0.0.1";
  int port = disco::default_port;
  std::uint64_t seed = 1;
  long steps = 0;
  bool wait_for_client = false, quiet = false;
  double speed = 1.0;
  app.add_option("--host", host, "the IPv4 address to listen on")->capture_default_str();
  app.add_option("--port", port, "the TCP port (0: any free one, printed)")->check(CLI::Range(0, 65535))->capture_default_str();
  app.add_option("--seed", seed, "the simulator's seed")->check(CLI::Range(1, 1000000000))->capture_default_str();
  app.add_option("--steps", steps, "stop after this many simulator steps (default: run until stopped)")
      ->check(CLI::Range(1L, 1000000000L));
  app.add_flag("--wait-for-client", wait_for_client,
               "start the simulation when the first client connects, at time 0 (a client then sees the in-process "
               "simulator's stream)");
  app.add_option("--speed", speed,
                 "run this many times faster than the robot (for tests): a drop every 10 ms / SPEED, its Time slot "
                 "still 10 ms after the last")
      ->check(CLI::Validator(  // NaN passes a range check (every comparison with it is false)
          [](const std::string& text) { return std::isfinite(std::strtod(text.c_str(), nullptr)) ? "" : "needs a finite number, got '" + text + "'"; },
          "FINITE"))
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_flag("--quiet", quiet, "no message per client");
  CLI11_PARSE(app, argc, argv);

  tcp::socket_handle listener;
  try {
    listener = tcp::listen_on(host, port);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pen_server: %s\n", e.what());
    return 1;
  }
  std::printf("pen_server: listening on %s:%d (seed %llu)\n", host.c_str(), tcp::bound_port(listener),
              static_cast<unsigned long long>(seed));
  std::fflush(stdout);
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);

  cb::pen_simulator sim(seed);
  disco::critter_state base;
  base.data_source = static_cast<std::int32_t>(disco::data_source::simulator);
  base.power_source = 1;  // battery
  base.bus_voltage = 140;
  base.battery = {140, 140, 140};
  base.cycle_time = 10;
  std::vector<client> clients;
  counters n;
  std::optional<std::array<double, 3>> command;  // the last control received in this simulator step
  bool started = !wait_for_client;
  long tick = 0;
  auto next_tick = clock_type::now();
  const auto period = std::chrono::duration_cast<clock_type::duration>(std::chrono::duration<double, std::milli>(10.0 / speed));
  while (stop_signal == 0 && !(steps > 0 && tick > 10 * steps)) {
    for (tcp::socket_handle c = tcp::accept_now(listener); c.open(); c = tcp::accept_now(listener)) {
      clients.push_back({std::move(c), {}});
      ++n.clients;
      if (!quiet) std::fprintf(stderr, "pen_server: a client connected (%zu now)\n", clients.size());
      if (!started) {
        started = true;
        next_tick = clock_type::now();
      }
    }
    if (started && clock_type::now() >= next_tick) {
      if (tick > 0 && tick % 10 == 0) {
        if (command) {
          sim.step(*command);
          command.reset();
        } else {
          sim.step();
        }
      }
      disco::critter_state state = disco::from_sensors(sim.sensors(), base);
      state.time_seconds = static_cast<std::int32_t>(tick / 100);
      state.time_microseconds = static_cast<std::int32_t>((tick % 100) * 10000);
      const std::string drop = disco::encode_state(state);
      for (std::size_t k = 0; k < clients.size();) {
        try {
          if (stopped_reading(clients[k], clock_type::now()))
            throw std::runtime_error("it took no bytes for a second (it stopped reading)");
          tcp::send_all(clients[k].socket, drop, clock_type::now() + std::chrono::seconds(1));
          clients[k].sent += drop.size();
          ++n.states_sent;
          ++k;
        } catch (const std::exception& e) {
          if (!quiet) std::fprintf(stderr, "pen_server: client dropped: %s\n", e.what());
          clients.erase(clients.begin() + static_cast<std::ptrdiff_t>(k));
          ++n.dropped_clients;
        }
      }
      ++tick;
      next_tick += period;
      if (clock_type::now() > next_tick + std::chrono::seconds(1)) next_tick = clock_type::now();  // fell behind
    }
    // Until the next tick: the clients' commands, and new clients.
    std::vector<pollfd> fds{{listener.fd(), POLLIN, 0}};
    for (const client& c : clients) fds.push_back({c.socket.fd(), POLLIN, 0});
    const auto wait = started ? std::chrono::duration_cast<std::chrono::milliseconds>(next_tick - clock_type::now() +
                                                                                     std::chrono::microseconds(999))
                              : std::chrono::milliseconds(100);
    if (::poll(fds.data(), fds.size(), static_cast<int>(std::max<long long>(0, wait.count()))) <= 0) continue;
    for (std::size_t k = clients.size(); k-- > 0;)
      if (fds[k + 1].revents != 0 && !read_client(clients[k], command, n, quiet)) {
        clients.erase(clients.begin() + static_cast<std::ptrdiff_t>(k));
        ++n.dropped_clients;
      }
  }
  std::printf("pen_server: %ld simulator steps, %llu state drops sent, %llu clients (%llu dropped), %llu control "
              "drops applied or kept, %llu refused, %llu other drops%s\n",
              tick / 10, static_cast<unsigned long long>(n.states_sent), static_cast<unsigned long long>(n.clients),
              static_cast<unsigned long long>(n.dropped_clients), static_cast<unsigned long long>(n.controls),
              static_cast<unsigned long long>(n.bad_controls), static_cast<unsigned long long>(n.other_drops),
              stop_signal != 0 ? " (stopped by a signal)" : "");
  return 0;
}

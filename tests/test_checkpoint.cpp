#include "nexting/io/checkpoint.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "nexting/learn/learner_bank.hpp"
#include "smooth_stream.hpp"

using nexting::learner_bank;
using nexting::sparse_features;
using nexting::td_lambda;
using nexting::trace_group;
using nexting::io::checkpoint;
using nexting::io::checkpoint_header;
using nexting::testing::smooth_stream;

namespace {

const std::vector<trace_group> groups = {trace_group::constant(0.0, 0.9), trace_group::constant(0.95, 0.9),
                                         trace_group::constant(0.99, 0.5), trace_group::state_dependent(0.9)};

std::string temporary(const std::string& name) {
  return (std::filesystem::path(NEXTING_TEST_TMP_DIR) / name).string();
}

template <class Scalar>
struct experiment {
  smooth_stream stream{5};
  learner_bank<Scalar> bank;
  sparse_features phi;
  typename learner_bank<Scalar>::vector r, gammas;
  static constexpr std::size_t p = 12;

  experiment()
      : bank(stream.dimension(), groups, {0, 1, 2, 3, 0, 1, 2, 3, 3, 2, 1, 0}, td_lambda{0.1 / 17.0}),
        phi(stream.dimension()),
        r(p),
        gammas(4) {}

  void step() {
    phi = stream.features();
    stream.advance();
    const auto& next = stream.sensors();
    gammas << 0.0, 0.95, 0.99, next[0] > 0.8 ? 0.1 : (next[1] < 0.2 ? 0.0 : 0.95);
    for (std::size_t i = 0; i < p; ++i) r[static_cast<Eigen::Index>(i)] = static_cast<Scalar>(next[i % 3] * (1 + i / 3));
    bank.step(phi, stream.features(), r, gammas);
  }

  checkpoint_header header() const {
    return {nexting::io::checkpoint_format_version, sizeof(Scalar), p, bank.feature_dimension(), 42};
  }
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

TEMPLATE_TEST_CASE("a restored bank continues bit for bit as one never interrupted", "[checkpoint]", float, double) {
  experiment<TestType> uninterrupted, first;
  for (int t = 0; t < 700; ++t) {
    uninterrupted.step();
    first.step();
  }
  // Save after 700 steps (traces mid-epoch, folds pending), through a file, into a fresh bank.
  checkpoint out(first.header());
  out.set("bank", first.bank.save_state());
  out.set("stream", "not used");
  // One file per precision: ctest runs the float and double cases at once.
  const std::string path = temporary("resume-" + std::to_string(sizeof(TestType)) + ".ckpt");
  out.save(path);
  const checkpoint_header expected = first.header();
  const checkpoint in = checkpoint::load(path, &expected);

  experiment<TestType> resumed;
  for (int t = 0; t < 700; ++t) resumed.stream.advance();  // the stream, as the simulator's state would be
  resumed.bank.restore_state(in.section("bank"));
  REQUIRE(resumed.bank.steps() == 700);
  for (int t = 0; t < 1500; ++t) {
    uninterrupted.step();
    resumed.step();
    for (std::size_t i = 0; i < experiment<TestType>::p; ++i) {
      REQUIRE(resumed.bank.predictions()[static_cast<Eigen::Index>(i)] ==
              uninterrupted.bank.predictions()[static_cast<Eigen::Index>(i)]);
      REQUIRE(resumed.bank.td_errors()[static_cast<Eigen::Index>(i)] ==
              uninterrupted.bank.td_errors()[static_cast<Eigen::Index>(i)]);
    }
  }
  for (std::size_t i = 0; i < experiment<TestType>::p; ++i) CHECK(resumed.bank.weights(i) == uninterrupted.bank.weights(i));
}

TEST_CASE("a damaged checkpoint is refused with a clear error and changes nothing", "[checkpoint][errors]") {
  experiment<float> e;
  for (int t = 0; t < 300; ++t) e.step();
  checkpoint out(e.header());
  out.set("bank", e.bank.save_state());
  const std::string path = temporary("damaged.ckpt");
  out.save(path);
  const std::string good = read_file(path);
  const checkpoint_header expected = e.header();
  CHECK_NOTHROW(checkpoint::load(path, &expected));

  const std::string before = e.bank.save_state();
  const auto refuses = [&](const std::string& bytes, const std::string& message) {
    write_file(path, bytes);
    CHECK_THROWS_WITH(checkpoint::load(path, &expected), Catch::Contains(message));
  };
  SECTION("truncated anywhere") {
    for (std::size_t size : {std::size_t{0}, std::size_t{7}, std::size_t{40}, good.size() / 2, good.size() - 1})
      refuses(good.substr(0, size), size < 56 ? "not a nexting checkpoint" : "truncated");
  }
  SECTION("any flipped byte") {
    std::mt19937_64 rng(3);
    for (int k = 0; k < 200; ++k) {
      std::string bad = good;
      const std::size_t at = k < 56 ? static_cast<std::size_t>(k) : rng() % bad.size();
      bad[at] = static_cast<char>(bad[at] ^ (1 + rng() % 255));
      write_file(path, bad);
      CHECK_THROWS_AS(checkpoint::load(path, &expected), nexting::invalid_input);
    }
  }
  SECTION("a wrong version, scalar type, shape or layout") {
    checkpoint_header h = expected;
    h.version = nexting::io::checkpoint_format_version + 1;
    refuses(checkpoint(h).serialise(), "format version " + std::to_string(h.version));
    h.version = 3;  // before a pipeline's state held its coder's and questions' configurations
    refuses(checkpoint(h).serialise(), "format version 3; this build reads version 4");
    h = expected;
    h.scalar_bytes = 8;
    refuses(checkpoint(h).serialise(), "holds float64 weights, this run uses float32");
    h = expected;
    h.gvf_count = 13;
    refuses(checkpoint(h).serialise(), "is for 13 GVFs");
    h = expected;
    h.layout_hash = 43;
    refuses(checkpoint(h).serialise(), "other questions or another tile-coder layout");
    refuses(std::string("NEXTCKPX") + good.substr(8), "wrong magic");
    refuses(good + "x", "trailing bytes");
  }
  SECTION("a bank state of another bank, or a damaged one") {
    learner_bank<float> other(e.bank.feature_dimension(), 12, trace_group::constant(0.9, 0.9), td_lambda{0.1 / 17.0});
    CHECK_THROWS_WITH(e.bank.restore_state(other.save_state()), Catch::Contains("other features, GVFs"));
    const std::string state = e.bank.save_state();
    for (std::size_t size : {std::size_t{3}, state.size() / 3, state.size() - 1})
      CHECK_THROWS_WITH(e.bank.restore_state(state.substr(0, size)), Catch::Contains("truncated"));
    CHECK_THROWS_WITH(e.bank.restore_state(state + "zz"), Catch::Contains("unexpected bytes"));
    CHECK_THROWS_WITH(checkpoint::load(temporary("missing.ckpt")), Catch::Contains("cannot open"));
    // A device or a folder is refused before any read (/dev/zero once read until memory ran out).
    CHECK_THROWS_WITH(checkpoint::load("/dev/zero"), Catch::Contains("/dev/zero is not a regular file"));
    CHECK_THROWS_WITH(checkpoint::load("/tmp"), Catch::Contains("is not a regular file"));
  }
  CHECK(e.bank.save_state() == before);  // nothing above changed the bank
}

TEST_CASE("killing a process while it saves always leaves the previous checkpoint whole", "[checkpoint][kill]") {
  // The child saves checkpoints 1, 2, 3, ... of 8 MB each, as fast as it can; the parent kills it with
  // SIGKILL at random moments. Whatever the moment, the file must load and be one whole checkpoint.
  const std::string path = temporary("killed.ckpt");
  std::filesystem::remove(path);
  std::mt19937_64 rng(11);
  int mid_save = 0;
  const int trials = 24;
  for (int trial = 0; trial < trials; ++trial) {
    int ready[2];
    REQUIRE(pipe(ready) == 0);
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      close(ready[0]);
      for (std::uint64_t k = 1;; ++k) {
        checkpoint c(checkpoint_header{nexting::io::checkpoint_format_version, 4, 1, 1, k});
        c.set("counter", std::to_string(k));
        c.set("payload", std::string(8u << 20, static_cast<char>('a' + k % 26)));
        c.save(path);
        if (k == 1 && write(ready[1], "1", 1) != 1) _exit(2);
      }
    }
    close(ready[1]);
    char byte = 0;
    REQUIRE(read(ready[0], &byte, 1) == 1);  // one checkpoint is whole on disk
    close(ready[0]);
    if (trial % 2 == 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % 40000));  // any moment
    } else {
      // Once the next save has begun (its temporary exists), a moment into it: however slow the build
      // (AddressSanitizer makes the in-memory part of a save slower), some kills land inside a save.
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (!std::filesystem::exists(path + ".tmp") && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % 2000));
    }
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    REQUIRE(WIFSIGNALED(status));
    if (std::filesystem::exists(path + ".tmp")) ++mid_save;
    const checkpoint c = checkpoint::load(path);
    const std::uint64_t k = std::stoull(c.section("counter"));
    CHECK(c.header().layout_hash == k);
    CHECK(c.section("payload") == std::string(8u << 20, static_cast<char>('a' + k % 26)));
    std::filesystem::remove(path + ".tmp");
  }
  WARN(mid_save << " of " << trials << " kills came in the middle of a save");
  CHECK(mid_save > 0);  // the test did kill saves in progress
}

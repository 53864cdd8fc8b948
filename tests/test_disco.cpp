#include "nexting/critterbot/disco.hpp"

#include <catch2/catch.hpp>
#include <cstdint>
#include <random>
#include <string>

using Catch::Matchers::Contains;
namespace disco = nexting::critterbot::disco;
namespace cb = nexting::critterbot;

namespace {

/// A state whose every word is distinct: word k holds 1000 + k (the Time slot included).
disco::critter_state numbered_state() {
  std::array<std::int32_t, disco::state_payload_size / 4> words{};
  for (std::size_t k = 0; k < words.size(); ++k) words[k] = 1000 + static_cast<std::int32_t>(k);
  return disco::critter_state::from_fields(words);
}

std::int32_t word_at(const std::string& bytes, std::size_t offset) {
  return disco::wire::get_int32(reinterpret_cast<const unsigned char*>(bytes.data()) + offset);
}

}  // namespace

TEST_CASE("a CritterStateDrop is framed little-endian with 372 bytes of payload at RLPark's offsets", "[disco]") {
  const std::string frame = disco::encode_state(numbered_state());
  REQUIRE(frame.size() == 4 + 16 + 4 + 372);
  // The header: name length 16, the name, payload size 372 = 0x174, least significant byte first.
  CHECK(frame.substr(0, 4) == std::string("\x10\x00\x00\x00", 4));
  CHECK(frame.substr(4, 16) == "CritterStateDrop");
  CHECK(frame.substr(20, 4) == std::string("\x74\x01\x00\x00", 4));
  const std::string payload = frame.substr(24);
  // RLPark's layout (DropDescriptors): DataSource at 0, the 8-byte Time at 4, PowerSource at 12, ...
  const disco::critter_state s = numbered_state();
  CHECK(word_at(payload, 0) == s.data_source);
  CHECK(word_at(payload, 4) == s.time_seconds);
  CHECK(word_at(payload, 8) == s.time_microseconds);
  CHECK(word_at(payload, 12) == s.power_source);
  CHECK(word_at(payload, 24) == s.battery[0]);
  CHECK(word_at(payload, 36) == s.motors[0].command);
  CHECK(word_at(payload, 40) == s.motors[0].speed);
  CHECK(word_at(payload, 80) == s.motors[2].temperature);
  CHECK(word_at(payload, 84) == s.accel[0]);
  CHECK(word_at(payload, 96) == s.mag[0]);
  CHECK(word_at(payload, 108) == s.rotation_velocity);
  CHECK(word_at(payload, 112) == s.ir_distance[0]);
  CHECK(word_at(payload, 148) == s.ir_distance[9]);
  CHECK(word_at(payload, 152) == s.ir_light[0]);
  CHECK(word_at(payload, 184) == s.light[0]);
  CHECK(word_at(payload, 200) == s.thermal[0]);
  CHECK(word_at(payload, 232) == s.bump[0]);
  CHECK(word_at(payload, 356) == s.bump[31]);
  CHECK(word_at(payload, 360) == s.error_flags);
  CHECK(word_at(payload, 364) == s.cycle_time);
  CHECK(word_at(payload, 368) == s.monitor_state);
  // A negative value is two's complement, little-endian.
  disco::critter_state negative;
  negative.accel[1] = -2;
  CHECK(disco::encode_state(negative).substr(24 + 88, 4) == std::string("\xfe\xff\xff\xff", 4));

  // 91 labels (the Time slot has none), in wire order.
  const auto& labels = disco::state_labels();
  REQUIRE(labels.size() == 91);
  CHECK(labels.front() == "DataSource");
  CHECK(labels[1] == "PowerSource");
  CHECK(labels[7] == "MotorCommand0");
  CHECK(labels[10] == "MotorTemperature0");
  CHECK(labels[26] == "IRDistance0");
  CHECK(labels[56] == "Bump0");
  CHECK(labels.back() == "MonitorState");
  const auto values = disco::labelled_values(s);
  REQUIRE(values.size() == 91);
  CHECK(values[0] == 1000);  // DataSource, word 0
  CHECK(values[1] == 1003);  // PowerSource, word 3: the Time slot is skipped
  CHECK(values.back() == 1092);
}

TEST_CASE("a CritterControlDrop is 68 bytes: mode, three commands, LED mode, 16 RGB colours", "[disco]") {
  disco::critter_control c;
  c.mode = static_cast<std::int32_t>(disco::motor_mode::xytheta_space);
  c.command = {10, -20, 5};
  c.led = static_cast<std::int32_t>(disco::led_mode::custom);
  for (std::size_t k = 0; k < 16; ++k) c.colours[k] = {static_cast<std::uint8_t>(k), 0x80, 0xff};
  const std::string frame = disco::encode_control(c);
  REQUIRE(frame.size() == 4 + 18 + 4 + 68);
  CHECK(frame.substr(0, 4) == std::string("\x12\x00\x00\x00", 4));
  CHECK(frame.substr(4, 18) == "CritterControlDrop");
  CHECK(frame.substr(22, 4) == std::string("\x44\x00\x00\x00", 4));
  const std::string payload = frame.substr(26);
  CHECK(word_at(payload, 0) == 1);
  CHECK(word_at(payload, 4) == 10);
  CHECK(word_at(payload, 8) == -20);
  CHECK(word_at(payload, 12) == 5);
  CHECK(word_at(payload, 16) == 7);
  CHECK(payload.substr(20, 3) == std::string("\x00\x80\xff", 3));
  CHECK(payload.substr(65, 3) == std::string("\x0f\x80\xff", 3));
  CHECK(disco::decode_control(payload) == c);
}

TEST_CASE("drops round-trip through frame_reader fed in pieces of any size", "[disco]") {
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int32_t> any(std::numeric_limits<std::int32_t>::min(),
                                                  std::numeric_limits<std::int32_t>::max());
  std::vector<disco::critter_state> sent;
  std::string stream;
  for (int k = 0; k < 50; ++k) {
    std::array<std::int32_t, disco::state_payload_size / 4> words{};
    for (auto& w : words) w = any(rng);
    sent.push_back(disco::critter_state::from_fields(words));
    stream += disco::encode_state(sent.back());
    if (k % 7 == 0) stream += disco::encode_frame("SomethingElse", "abc");  // another drop, skipped by name
  }
  disco::frame_reader reader;
  std::vector<disco::critter_state> received;
  std::size_t others = 0;
  std::size_t at = 0;
  std::uniform_int_distribution<std::size_t> piece(1, 700);
  disco::frame f;
  while (at < stream.size()) {
    const std::size_t n = std::min(piece(rng), stream.size() - at);
    reader.feed(stream.data() + at, n);
    at += n;
    while (reader.next(f)) {
      if (f.name == disco::state_drop_name)
        received.push_back(disco::decode_state(f.payload));
      else
        ++others;
    }
  }
  CHECK(reader.pending() == 0);
  CHECK(others == 8);
  REQUIRE(received.size() == sent.size());
  for (std::size_t k = 0; k < sent.size(); ++k) CHECK(received[k] == sent[k]);
}

TEST_CASE("short, long and garbled drops are refused by name, never read past their bytes", "[disco]") {
  CHECK_THROWS_WITH(disco::decode_state(std::string(371, '\0')), Contains("371 bytes, expected 372"));
  CHECK_THROWS_WITH(disco::decode_state(std::string(376, '\0')), Contains("376 bytes, expected 372"));
  CHECK_THROWS_WITH(disco::decode_control(std::string(3, '\0')), Contains("3 bytes, expected 68"));
  CHECK_THROWS_WITH(disco::encode_frame("", "x"), Contains("1 to 100 characters"));

  const auto refuses = [](const std::string& bytes, const std::string& why) {
    disco::frame_reader reader;
    reader.feed(bytes.data(), bytes.size());
    disco::frame f;
    CHECK_THROWS_WITH(reader.next(f), Contains(why));
  };
  refuses(std::string("\x00\x00\x00\x00", 4), "name length is 0");
  refuses(std::string("\x65\x00\x00\x00", 4), "name length is 101");
  refuses(std::string("\xff\xff\xff\xff", 4), "name length is -1");
  refuses(std::string("\x02\x00\x00\x00" "A\x01", 6), "byte 1 at 1, not printable");
  refuses(std::string("\x01\x00\x00\x00" "A" "\xff\xff\xff\xff", 9), "payload of -1 bytes");
  refuses(std::string("\x01\x00\x00\x00" "A" "\x01\x00\x01\x00", 9), "payload of 65537 bytes");

  // A frame cut short is simply not complete yet.
  const std::string whole = disco::encode_state(numbered_state());
  disco::frame_reader reader;
  reader.feed(whole.data(), whole.size() - 1);
  disco::frame f;
  CHECK_FALSE(reader.next(f));
  reader.feed(whole.data() + whole.size() - 1, 1);
  CHECK(reader.next(f));
  CHECK(disco::decode_state(f.payload) == numbered_state());
}

TEST_CASE("an observation maps onto the paper's 53 sensors as a log row does", "[disco]") {
  const disco::critter_state s = numbered_state();
  const Eigen::VectorXd x = disco::to_sensors(s, {3, -4, 5});
  REQUIRE(x.size() == static_cast<Eigen::Index>(cb::sensor_count));
  CHECK(x[cb::sensor_index("IRDistance0")] == s.ir_distance[0]);
  CHECK(x[cb::sensor_index("IRDistance9")] == s.ir_distance[9]);
  CHECK(x[cb::sensor_index("Light3")] == s.light[3]);
  CHECK(x[cb::sensor_index("IRLight7")] == s.ir_light[7]);
  CHECK(x[cb::sensor_index("Thermal5")] == s.thermal[5]);
  CHECK(x[cb::sensor_index("RotationalVelocity")] == s.rotation_velocity);
  CHECK(x[cb::sensor_index("MagY")] == s.mag[1]);
  CHECK(x[cb::sensor_index("AccelZ")] == s.accel[2]);
  CHECK(x[cb::sensor_index("MotorSpeed1")] == s.motors[1].speed);
  CHECK(x[cb::sensor_index("MotorVoltage2")] == s.motors[2].command);
  CHECK(x[cb::sensor_index("MotorCurrent0")] == s.motors[0].current);
  CHECK(x[cb::sensor_index("MotorTemperature1")] == s.motors[1].temperature);
  CHECK(x[cb::sensor_index("OverheatingFlag")] == (s.monitor_state & 1));
  CHECK(x[cb::sensor_index("LastAction1")] == -4);
  disco::critter_state hot;
  hot.monitor_state = 0x81;  // bit 0x1: the motors' temperature
  CHECK(disco::to_sensors(hot, {0, 0, 0})[cb::sensor_index("OverheatingFlag")] == 1.0);
}

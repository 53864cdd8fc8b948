// Writes the seed corpora of the fuzz targets into tests/fuzz/corpus/ (run by hand when a format
// changes: build-fuzz/tests/fuzz/fuzz_seeds tests/fuzz/corpus ../shared/data/critterbot).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_bank.hpp"
#include "nexting/critterbot/disco.hpp"

namespace {

void write(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string head_lines(const std::filesystem::path& path, int lines) {
  std::ifstream in(path, std::ios::binary);
  std::string out, line;
  for (int k = 0; k < lines && std::getline(in, line); ++k) out += line + "\n";
  return out;
}

std::string doubles(std::uint8_t mode, const std::vector<double>& values) {
  std::string out(1, static_cast<char>(mode));
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  const std::filesystem::path corpus = argv[1], logs = argv[2];

  // Checkpoints: a bank after some steps, whole (odd byte) and as a payload (even byte).
  auto bank = nexting::fuzz::make_bank();
  nexting::fuzz::exercise(bank);
  nexting::io::checkpoint c(nexting::fuzz::bank_header());
  c.set("bank", bank.save_state());
  const std::string file = c.serialise();
  write(corpus / "checkpoint" / "whole", "\x01" + file);
  write(corpus / "checkpoint" / "payload", "\x00" + file.substr(nexting::io::checkpoint_header_size));

  // Logs: the head of the real log, strict and skipping, and the shared unit-test log.
  const std::string real = head_lines(logs / "wandering-first-50s.crtrlog", 25);
  write(corpus / "crtrlog" / "real-strict", "\x00" + real);
  write(corpus / "crtrlog" / "real-skipping", "\x01" + real);
  std::ifstream small(logs / "unittesting01.crtrlog", std::ios::binary);
  write(corpus / "crtrlog" / "unittesting01", "\x00" + std::string(std::istreambuf_iterator<char>(small), {}));

  // Disco streams (the first byte picks the piece size): state and control drops, another drop, a
  // truncated one, a short state and a garbled header.
  namespace disco = nexting::critterbot::disco;
  disco::critter_state state;
  for (std::size_t k = 0; k < 10; ++k) state.ir_distance[k] = static_cast<std::int32_t>(20 * k);
  state.monitor_state = 1;
  disco::critter_control control;
  control.command = {10, -10, 0};
  const std::string drops = disco::encode_state(state) + disco::encode_control(control) +
                            disco::encode_frame("FftAudioDrop", std::string(72, '\x01')) + disco::encode_state(state);
  write(corpus / "disco" / "drops", "\x07" + drops);
  write(corpus / "disco" / "truncated", "\x3f" + drops.substr(0, drops.size() - 5));
  write(corpus / "disco" / "short-state", "\x00" + disco::encode_frame(disco::state_drop_name, std::string(368, '\0')));
  write(corpus / "disco" / "garbled", "\x01" + disco::encode_state(state).substr(3) + disco::encode_state(state));

  // Tile coder inputs: ordinary, clamped, huge, NaN and infinite values.
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  write(corpus / "tile_coder" / "unit", doubles(0, {0, 1, 0, 1, 0.25, 0.5, 0.75, 1.0, 0.0, 0.999}));
  write(corpus / "tile_coder" / "clamped-hashed", doubles(3, {-5, 5, 10, 20, -7, 30, 1e300, -1e300, 5e-324, 0}));
  write(corpus / "tile_coder" / "non-finite", doubles(1, {0, 1, -1e308, 1e308, nan, 0.5, inf, -inf, 0.5, nan}));
  return 0;
}

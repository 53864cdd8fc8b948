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

  // Tile coder inputs: ordinary, clamped, huge, NaN and infinite values.
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  write(corpus / "tile_coder" / "unit", doubles(0, {0, 1, 0, 1, 0.25, 0.5, 0.75, 1.0, 0.0, 0.999}));
  write(corpus / "tile_coder" / "clamped-hashed", doubles(3, {-5, 5, 10, 20, -7, 30, 1e300, -1e300, 5e-324, 0}));
  write(corpus / "tile_coder" / "non-finite", doubles(1, {0, 1, -1e308, 1e308, nan, 0.5, inf, -inf, 0.5, nan}));
  return 0;
}

#include "nexting/io/npy.hpp"

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
std::string temp_path(const char* name) { return (std::string(NEXTING_TEST_TMP_DIR) + "/") + name; }
}  // namespace

TEST_CASE("write_npy writes a .npy version 1.0 file numpy can read", "[npy]") {
  const std::vector<double> data = {1.0, 2.5, -3.0, 4.0, 5.0, 6.0};
  const std::string path = temp_path("matrix.npy");
  nexting::io::write_npy(path, data, {2, 3});
  const std::string file = slurp(path);
  REQUIRE(file.size() >= 10);
  CHECK(file.compare(0, 8, std::string("\x93NUMPY\x01\x00", 8)) == 0);
  const std::size_t header_length = static_cast<unsigned char>(file[8]) | static_cast<unsigned char>(file[9]) << 8;
  CHECK((10 + header_length) % 64 == 0);  // the format aligns the data
  const std::string header = file.substr(10, header_length);
  CHECK(header.find("'descr': '<f8'") != std::string::npos);
  CHECK(header.find("'fortran_order': False") != std::string::npos);
  CHECK(header.find("'shape': (2, 3)") != std::string::npos);
  CHECK(header.back() == '\n');
  REQUIRE(file.size() == 10 + header_length + data.size() * sizeof(double));
  std::vector<double> back(data.size());
  std::memcpy(back.data(), file.data() + 10 + header_length, back.size() * sizeof(double));
  CHECK(back == data);
  CHECK_THROWS_WITH(nexting::io::write_npy(path, data, {4, 2}), Catch::Contains("shape has 8 elements but the data has 6"));
}

TEST_CASE("a 1-D shape is written as a one-element tuple", "[npy]") {
  const std::vector<float> data = {1, 2, 3};
  const std::string path = temp_path("vector.npy");
  nexting::io::write_npy(path, data, {3});
  CHECK(slurp(path).find("'shape': (3,)") != std::string::npos);
  CHECK(slurp(path).find("'<f4'") != std::string::npos);
}

TEST_CASE("npy_row_writer streams rows and records the final count", "[npy]") {
  const std::string path = temp_path("rows.npy");
  {
    nexting::io::npy_row_writer<float> writer(path, 2);
    for (int k = 0; k < 5; ++k) {
      const float row[2] = {static_cast<float>(k), static_cast<float>(-k)};
      writer.append(row);
    }
    CHECK(writer.rows() == 5);
  }  // the destructor finishes the file
  const std::string file = slurp(path);
  CHECK(file.find("'shape': (5, 2)") != std::string::npos);
  REQUIRE(file.size() == 128 + 5 * 2 * sizeof(float));
  float last[2];
  std::memcpy(last, file.data() + 128 + 8 * sizeof(float), sizeof last);
  CHECK(last[0] == 4.0f);
  CHECK(last[1] == -4.0f);
  CHECK_THROWS_WITH(nexting::io::npy_row_writer<float>("/nonexistent-dir/x.npy", 2), Catch::Contains("cannot open"));
}

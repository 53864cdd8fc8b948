// Write errors of the .npy writers: named with the file and the reason where they happen.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "nexting/io/npy.hpp"

using Catch::Matchers::Contains;

TEST_CASE("npy writers report a failed write with the file and strerror", "[npy]") {
  const std::vector<float> data(1000, 1.0f);
  CHECK_THROWS_WITH(nexting::io::write_npy("/dev/full", data, {1000}),
                    Contains("/dev/full") && Contains("No space left on device"));
  CHECK_THROWS_WITH(nexting::io::npy_row_writer<float>("/dev/full", 4),
                    Contains("/dev/full") && Contains("No space left on device"));
  CHECK_THROWS_WITH(nexting::io::npy_row_writer<float>("/nonexistent-dir/x.npy", 4),
                    Contains("cannot open") && Contains("No such file or directory"));
}

TEST_CASE("npy_row_writer continues a file cut back to its first rows", "[npy]") {
  const std::string path = std::string(NEXTING_TEST_TMP_DIR) + "/continued.npy";
  {
    nexting::io::npy_row_writer<double> writer(path, 2);
    for (int k = 0; k < 10; ++k) {
      const double row[2] = {double(k), -double(k)};
      writer.append(row);
    }
    writer.flush();
  }
  {
    nexting::io::npy_row_writer<double> writer(path, 2, 4);  // rows 4..9 dropped
    const double row[2] = {40, -40};
    writer.append(row);
    writer.finish();
  }
  CHECK(std::filesystem::file_size(path) == 128 + 5 * 2 * sizeof(double));
  nexting::io::npy_row_writer<double> moved;
  moved = nexting::io::npy_row_writer<double>(path, 2, 5);
  CHECK(moved.rows() == 5);
  CHECK_THROWS_WITH(nexting::io::npy_row_writer<double>(path, 2, 6), Contains("fewer than"));
  CHECK_THROWS_WITH(nexting::io::npy_row_writer<float>(path, 2, 1), Contains("is not a <f4 file"));
}

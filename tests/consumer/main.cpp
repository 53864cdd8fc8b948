// Consumer of an installed nexting. Kept trivial for now (config macros only); may later use the API.
#include <cstdio>
#include <nexting/nexting.hpp>

int main() {
  std::printf("nexting %d.%d.%d\n", NEXTING_VERSION_MAJOR, NEXTING_VERSION_MINOR, NEXTING_VERSION_PATCH);
  return 0;
}

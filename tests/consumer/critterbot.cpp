// An outside program that asks for the Critterbot component (find_package(nexting COMPONENTS critterbot)):
// the paper's tile coder over the robot's 53 sensors gives 457 active features out of 6065.
#include <cstdio>
#include <nexting/critterbot/adapter.hpp>

int main() {
  namespace cb = nexting::critterbot;
  const nexting::tile_coder coder = cb::make_tile_coder(1);
  std::printf("critterbot: %zu sensors, n = %zu, %zu active\n", cb::sensor_count, coder.dimension(),
              coder.active_count());
  return coder.dimension() == cb::paper_feature_count && coder.active_count() == cb::paper_active_count ? 0 : 1;
}

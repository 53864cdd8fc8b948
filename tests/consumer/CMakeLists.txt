# A minimal outside project that uses an *installed* nexting via find_package.
# Built by tests/consumer/run_consumer_test.cmake (ctest: install_and_consume).
cmake_minimum_required(VERSION 3.16)
project(nexting_consumer CXX)

find_package(nexting REQUIRED)
message(STATUS "nexting_consumer: found nexting ${nexting_VERSION} in ${nexting_DIR}")

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE nexting::nexting)

# The robot's layer is a component of its own: only a program that asks for it gets its headers.
find_package(nexting REQUIRED COMPONENTS critterbot)
add_executable(consumer_critterbot critterbot.cpp)
target_link_libraries(consumer_critterbot PRIVATE nexting::critterbot)

# A project outside kinefit's tree that uses an installed kinefit (tests/consumer/run.sh).
cmake_minimum_required(VERSION 3.18)
project(kinefit_consumer LANGUAGES CXX)
find_package(kinefit 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE kinefit::kinefit)

# A program that uses ilslam as a user's project would: find_package(ilslam) on an installed copy, nothing from
# the source tree. Built and run by the test Install.ConsumerBuildsAgainstTheInstalledPackage (run_test.cmake).
cmake_minimum_required(VERSION 3.22)
project(ilslam_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(ilslam 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE ilslam::ilslam)

# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.16)
project(opencv_dt_install_check CXX)
find_package(opencv_dt REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer opencv_dt::opencv_dt)

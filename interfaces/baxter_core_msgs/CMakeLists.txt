cmake_minimum_required(VERSION 3.10)
project(baxter_core_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation)

add_message_files(DIRECTORY msg)
generate_messages()

catkin_package(CATKIN_DEPENDS message_runtime)

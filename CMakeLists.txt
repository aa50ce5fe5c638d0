cmake_minimum_required(VERSION 3.0.2)
project(fsa_evolve)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs actionlib_msgs)

catkin_python_setup()

add_message_files(FILES EvolutionStatus.msg JasmineSensors.msg JasmineFitness.msg JasminePhenome.msg
  JasmineBridgeStatus.msg JasmineShadow.msg ExecutiveStatus.msg FsaTransition.msg FsaStructure.msg FsaStateInfo.msg)
add_service_files(FILES UploadPhenome.srv ResetWorld.srv)
add_action_files(FILES Skill.action RunFsa.action)
generate_messages(DEPENDENCIES std_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs actionlib_msgs)

file(GLOB FSA_EVOLVE_SCRIPTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} scripts/*.py)
catkin_install_python(PROGRAMS ${FSA_EVOLVE_SCRIPTS}
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch config
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB FSA_EVOLVE_ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/rostest/*.test)
  foreach(T ${FSA_EVOLVE_ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()

cmake_minimum_required(VERSION 3.0.2)
project(fsa_evolve)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs actionlib_msgs)

catkin_python_setup()

add_message_files(FILES EvolutionStatus.msg JasmineSensors.msg JasmineFitness.msg JasminePhenome.msg
  JasmineBridgeStatus.msg JasmineShadow.msg ExecutiveStatus.msg FsaTransition.msg FsaStructure.msg FsaStateInfo.msg FsaMachine.msg)
add_service_files(FILES UploadPhenome.srv ResetWorld.srv Referee.srv)
add_action_files(FILES Skill.action RunFsa.action)
generate_messages(DEPENDENCIES std_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs actionlib_msgs)

# Installed node scripts start with the interpreter given as PYTHON_EXECUTABLE (the venv's),
# not "env python" as catkin_install_python writes, which runs whatever is first on PATH.
file(GLOB FSA_EVOLVE_SCRIPTS scripts/*.py)
foreach(script ${FSA_EVOLVE_SCRIPTS})
  get_filename_component(name ${script} NAME)
  file(READ ${script} body)
  string(REGEX REPLACE "^#![^\n]*\n" "" body "${body}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/installspace_scripts/${name} "#!${PYTHON_EXECUTABLE}\n${body}")
  install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/installspace_scripts/${name}
    DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()

install(DIRECTORY launch config urdf rviz
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB FSA_EVOLVE_ROSTESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/rostest/*.test)
  foreach(T ${FSA_EVOLVE_ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()

# csro_envs: what is learned about. Knows nothing of learning.
# envs/mujoco/ is compiled only with the MuJoCo backend (CSRO_HAVE_MUJOCO, see the top level).
file(GLOB_RECURSE CSRO_ENVS_SOURCES CONFIGURE_DEPENDS *.cpp)
if(NOT CSRO_HAVE_MUJOCO)
  list(FILTER CSRO_ENVS_SOURCES EXCLUDE REGEX "/envs/mujoco/")
endif()
add_library(csro_envs STATIC ${CSRO_ENVS_SOURCES})
csro_target_defaults(csro_envs)
target_link_libraries(csro_envs PUBLIC Eigen3::Eigen box2d::box2d PkgConfig::ODE)
target_compile_definitions(csro_envs PUBLIC CSRO_HAVE_MUJOCO=${CSRO_HAVE_MUJOCO})
if(CSRO_HAVE_MUJOCO)
  target_link_libraries(csro_envs PUBLIC csro_mujoco)
  # the MJCF models: envs/mujoco/models/*.xml, embedded as string literals (models.cpp includes them)
  set(CSRO_MJCF_FILES ant half_cheetah hopper humanoid walker2d)
  list(TRANSFORM CSRO_MJCF_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/mujoco/models/)
  list(TRANSFORM CSRO_MJCF_FILES APPEND .xml)
  set(CSRO_MJCF_TEXT ${CMAKE_CURRENT_BINARY_DIR}/generated/envs/mujoco/model_text.inc)
  add_custom_command(OUTPUT ${CSRO_MJCF_TEXT}
    COMMAND ${CMAKE_COMMAND} -DMODELS_DIR=${CMAKE_CURRENT_SOURCE_DIR}/mujoco/models -DOUT=${CSRO_MJCF_TEXT}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/mujoco/embed_models.cmake
    DEPENDS ${CSRO_MJCF_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/mujoco/embed_models.cmake
    COMMENT "Embedding the MJCF models")
  target_sources(csro_envs PRIVATE ${CSRO_MJCF_TEXT})
  target_include_directories(csro_envs PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
endif()

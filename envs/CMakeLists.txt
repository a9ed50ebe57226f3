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
endif()

# csro_envs: what is learned about. Knows nothing of learning.
file(GLOB_RECURSE CSRO_ENVS_SOURCES CONFIGURE_DEPENDS *.cpp)
if(CSRO_ENVS_SOURCES)
  add_library(csro_envs STATIC ${CSRO_ENVS_SOURCES})
  csro_target_defaults(csro_envs)
  target_link_libraries(csro_envs PUBLIC Eigen3::Eigen box2d::box2d PkgConfig::ODE)
else()
  # header-only until the first environment lands
  add_library(csro_envs INTERFACE)
  target_include_directories(csro_envs INTERFACE ${PROJECT_SOURCE_DIR})
  target_link_libraries(csro_envs INTERFACE Eigen3::Eigen box2d::box2d PkgConfig::ODE)
endif()

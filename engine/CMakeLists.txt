# csro_engine: everything that learns (memory, RNG, threads, config, nn, trainers, data, eval).
# csro_pipeline: the stages of a run (engine/pipeline/), instantiated for every env and learner.
# csro_app: the CLI's subcommands (parse, resolve the config, call the pipeline).
# csro_dist: the processes of a command (engine/dist/), the only code that sees MPI's headers.
add_library(csro_dist STATIC dist/world.cpp dist/work_queue.cpp)
csro_target_defaults(csro_dist)
target_link_libraries(csro_dist PUBLIC fmt::fmt Threads::Threads)
target_compile_definitions(csro_dist PRIVATE CSRO_HAVE_MPI=${CSRO_HAVE_MPI})
if(CSRO_HAVE_MPI)
  target_link_libraries(csro_dist PRIVATE MPI::MPI_C)
endif()

file(GLOB_RECURSE CSRO_ENGINE_SOURCES CONFIGURE_DEPENDS *.cpp)
list(FILTER CSRO_ENGINE_SOURCES EXCLUDE REGEX "/engine/(app|dist|pipeline)/")
add_library(csro_engine STATIC ${CSRO_ENGINE_SOURCES})
csro_target_defaults(csro_engine)
target_link_libraries(csro_engine
  PUBLIC csro_dist csro_kernels Eigen3::Eigen tomlplusplus::tomlplusplus fmt::fmt nlohmann_json::nlohmann_json
         Threads::Threads hdf5::hdf5 PkgConfig::NETTLE)
target_include_directories(csro_engine SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})

file(GLOB_RECURSE CSRO_PIPELINE_SOURCES CONFIGURE_DEPENDS pipeline/*.cpp)
add_library(csro_pipeline STATIC ${CSRO_PIPELINE_SOURCES})
csro_target_defaults(csro_pipeline)
target_link_libraries(csro_pipeline PUBLIC csro_engine csro_envs)

file(GLOB_RECURSE CSRO_APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
list(FILTER CSRO_APP_SOURCES EXCLUDE REGEX "/engine/app/main\\.cpp$")
add_library(csro_app STATIC ${CSRO_APP_SOURCES})
csro_target_defaults(csro_app)
target_link_libraries(csro_app PUBLIC csro_pipeline CLI11::CLI11)

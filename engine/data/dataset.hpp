// Offline task datasets (spec 7.2), the header most code includes:
//   dataset_info.hpp     DatasetInfo and TransitionArrays, what a task's dataset holds
//   dataset_file.hpp     the HDF5 file: its layout, write_dataset, load_dataset, read_dataset_info
//   dataset_builder.hpp  DatasetBuilder, trajectories collected in memory and written in one go
//   task_buffer.hpp      TaskBuffer, one task's transitions in memory and batch sampling
#pragma once

#include "engine/data/dataset_builder.hpp"
#include "engine/data/dataset_file.hpp"
#include "engine/data/dataset_info.hpp"
#include "engine/data/task_buffer.hpp"

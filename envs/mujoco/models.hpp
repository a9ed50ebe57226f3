// The five MJCF models of the MuJoCo reference backend, written from the numbers of
// environments.md section 3 in local coordinates (section 6). models/*.xml are their one source,
// embedded in the binary at build time (embed_models.cmake), so it needs no files at run time.
#pragma once

#include <string>
#include <string_view>

namespace csro::envs::mujoco {

enum class Robot { kHalfCheetah, kHopper, kWalker2d, kAnt, kHumanoid };

// The model as the task uses it.
std::string_view model_xml(Robot robot) noexcept;
// "half_cheetah", "hopper", ... (the models/ file stem)
std::string_view model_name(Robot robot) noexcept;
// The spec 4.6 test variant: the root joints removed (torso welded to the world) and contacts
// disabled, gravity on. Every root joint is one line holding name="root.
std::string welded_xml(std::string_view xml);

}  // namespace csro::envs::mujoco

// The three kinds of contact of a scene, each with its own constants.
#pragma once

#include "crater/contact/contact_parameters.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

struct ContactModel {
  ContactParameters grain_grain;
  ContactParameters grain_projectile;
  ContactParameters grain_wall;

  static ContactModel from_scene(const SceneConfig& s) {
    return ContactModel{
        make_contact_parameters(s.grain_material, s.grain_material, s.grain_grain, s.contact_law),
        make_contact_parameters(s.grain_material, s.projectile.material, s.grain_projectile,
                                s.contact_law),
        make_contact_parameters(s.grain_material, s.wall_material, s.grain_wall, s.contact_law)};
  }
};

}  // namespace crater

#pragma once
// How an entity looks: material colours, hidden nodes and body scale from the scenario's
// Appearance.
#include <vector>

#include <Eigen/Core>

#include "scenario/scenario.h"
#include "sim/assets/model.h"

namespace skytrack::sim::assets {

struct Look {
  std::vector<Rgb> material_rgb;     // one per model material
  std::vector<bool> node_visible;    // one per model node
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  // model axes x (forward), y (left), z (up)
};

// The height of person.gltf standing, metres (scale z = height_m / this).
constexpr double kPersonModelHeight_m = 1.75;

// A person: materials shirt, trousers, skin, hat, bag, hair, shoes take the appearance's colours;
// "sleeves" (the forearms) takes the shirt's with long_sleeves, else the skin's; the "hat", "bag"
// and "hair" nodes are hidden unless the appearance shows them; scale is
// {build, build, height_m / 1.75}. Materials with other names keep their file colour.
Look PersonLook(const Model& model, const scenario::Appearance& appearance);

// A vehicle: material "body" takes appearance.body; everything else as in the file; scale 1.
Look VehicleLook(const Model& model, const scenario::Appearance& appearance);

// A static object (building, tree, wall): material colours as in the file except the
// material named `tint_material` (e.g. "walls", "wall", "crown"), which takes `colour`.
Look StaticLook(const Model& model, const std::string& tint_material, const scenario::Colour& colour);

}  // namespace skytrack::sim::assets

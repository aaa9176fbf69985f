#include "sim/assets/appearance.h"

namespace skytrack::sim::assets {
namespace {

Rgb ToRgb(const scenario::Colour& c) {
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

Look FileLook(const Model& model) {
  Look look;
  for (const Material& m : model.materials) look.material_rgb.push_back(m.base_rgb);
  look.node_visible.assign(model.nodes.size(), true);
  return look;
}

void SetMaterial(const Model& model, Look* look, const std::string& name, const scenario::Colour& c) {
  const int i = model.FindMaterial(name);
  if (i >= 0) look->material_rgb[i] = ToRgb(c);
}

}  // namespace

Look PersonLook(const Model& model, const scenario::Appearance& appearance) {
  Look look = FileLook(model);
  SetMaterial(model, &look, "shirt", appearance.shirt);
  SetMaterial(model, &look, "trousers", appearance.trousers);
  SetMaterial(model, &look, "skin", appearance.skin);
  SetMaterial(model, &look, "hat", appearance.hat_colour);
  const int hat = model.FindNode("hat");
  if (hat >= 0 && !appearance.hat) look.node_visible[hat] = false;
  look.scale = Eigen::Vector3d(appearance.build, appearance.build,
                               appearance.height_m / kPersonModelHeight_m);
  return look;
}

Look VehicleLook(const Model& model, const scenario::Appearance& appearance) {
  Look look = FileLook(model);
  SetMaterial(model, &look, "body", appearance.body);
  return look;
}

Look StaticLook(const Model& model, const std::string& tint_material, const scenario::Colour& colour) {
  Look look = FileLook(model);
  SetMaterial(model, &look, tint_material, colour);
  return look;
}

}  // namespace skytrack::sim::assets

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

void Show(const Model& model, Look* look, const std::string& node, bool visible) {
  const int i = model.FindNode(node);
  if (i >= 0 && !visible) look->node_visible[i] = false;
}

}  // namespace

Look PersonLook(const Model& model, const scenario::Appearance& appearance) {
  Look look = FileLook(model);
  SetMaterial(model, &look, "shirt", appearance.shirt);
  SetMaterial(model, &look, "trousers", appearance.trousers);
  SetMaterial(model, &look, "skin", appearance.skin);
  SetMaterial(model, &look, "hat", appearance.hat_colour);
  SetMaterial(model, &look, "sleeves", appearance.long_sleeves ? appearance.shirt : appearance.skin);
  SetMaterial(model, &look, "bag", appearance.bag_colour);
  SetMaterial(model, &look, "hair", appearance.hair_colour);
  SetMaterial(model, &look, "shoes", appearance.shoes);
  Show(model, &look, "hat", appearance.hat);
  Show(model, &look, "bag", appearance.bag);
  Show(model, &look, "hair", appearance.hair);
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

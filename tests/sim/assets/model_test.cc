#include "sim/assets/model.h"

#include <cstdio>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/assets/appearance.h"

namespace skytrack::sim::assets {
namespace {

const std::string kScenes = SKYTRACK_SCENES_DIR;

std::set<std::string> NodeNames(const Model& m) {
  std::set<std::string> s;
  for (const Node& n : m.nodes) s.insert(n.name);
  return s;
}

std::set<std::string> MaterialNames(const Model& m) {
  std::set<std::string> s;
  for (const Material& x : m.materials) s.insert(x.name);
  return s;
}

TEST(LoadModel, PersonHasTheArticulatedNodesAndMaterials) {
  ModelHandle m = LoadModel(kScenes + "/person.gltf");
  const std::set<std::string> names = NodeNames(*m);
  for (const char* n : {"pelvis", "torso", "head", "hat", "upper_arm_l", "lower_arm_l", "upper_arm_r",
                        "lower_arm_r", "upper_leg_l", "lower_leg_l", "upper_leg_r", "lower_leg_r"})
    EXPECT_EQ(names.count(n), 1u) << n;
  EXPECT_EQ(MaterialNames(*m), (std::set<std::string>{"shirt", "trousers", "skin", "hat", "shoes",
                                                   "sleeves", "bag", "hair"}));
  EXPECT_LE(m->triangle_count(), 1500u);
  // Parents come first, and the limbs hang from the right parents.
  for (size_t i = 0; i < m->nodes.size(); ++i) EXPECT_LT(m->nodes[i].parent, static_cast<int>(i));
  EXPECT_EQ(m->nodes[m->nodes[m->FindNode("lower_leg_l")].parent].name, "upper_leg_l");
  EXPECT_EQ(m->nodes[m->nodes[m->FindNode("lower_arm_r")].parent].name, "upper_arm_r");
  EXPECT_EQ(m->nodes[m->nodes[m->FindNode("hat")].parent].name, "head");
  // The shirt keeps its file colour.
  const Material& shirt = m->materials[m->FindMaterial("shirt")];
  EXPECT_NEAR(shirt.base_rgb[2], 0.7f, 1e-5);
}

TEST(LoadModel, VehiclesTreesAndBoxesHaveTheirMaterials) {
  EXPECT_EQ(MaterialNames(*LoadModel(kScenes + "/car.gltf")),
            (std::set<std::string>{"body", "glass", "tyre", "light"}));
  EXPECT_EQ(MaterialNames(*LoadModel(kScenes + "/truck.gltf")),
            (std::set<std::string>{"body", "glass", "tyre", "light"}));
  EXPECT_EQ(MaterialNames(*LoadModel(kScenes + "/tree.gltf")), (std::set<std::string>{"trunk", "crown"}));
  EXPECT_EQ(MaterialNames(*LoadModel(kScenes + "/building.gltf")), (std::set<std::string>{"walls", "roof"}));
  EXPECT_EQ(MaterialNames(*LoadModel(kScenes + "/wall.gltf")), (std::set<std::string>{"wall"}));
  EXPECT_LE(LoadModel(kScenes + "/truck.gltf")->triangle_count(), 2000u);
  EXPECT_LE(LoadModel(kScenes + "/tree.gltf")->triangle_count(), 400u);
  EXPECT_LE(LoadModel(kScenes + "/building.gltf")->triangle_count(), 50u);
}

TEST(LoadModel, MissingFileIsAnInputErrorNamingTheFile) {
  const std::string path = kScenes + "/no_such_mesh.gltf";
  try {
    LoadModel(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

TEST(LoadModel, UnreadableFileIsAnInputErrorNamingTheFile) {
  const std::string path = ::testing::TempDir() + "/garbage.gltf";
  std::ofstream(path) << "{ this is not glTF";
  try {
    LoadModel(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot read mesh file"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(MeshLibrary, CachesByResolvedPath) {
  MeshLibrary lib(kScenes);
  ModelHandle a = lib.Get("person.gltf");
  ModelHandle b = lib.Get(kScenes + "/./person.gltf");
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(lib.size(), 1u);
  EXPECT_THROW(lib.Get("missing.gltf"), InputError);
}

TEST(Appearance, PersonColoursHatAndScale) {
  ModelHandle m = LoadModel(kScenes + "/person.gltf");
  scenario::Appearance app;
  app.shirt = {1, 1, 1};
  app.height_m = 1.9;
  app.build = 1.2;
  Look look = PersonLook(*m, app);
  EXPECT_EQ(look.material_rgb[m->FindMaterial("shirt")], (Rgb{1, 1, 1}));
  EXPECT_FALSE(look.node_visible[m->FindNode("hat")]);
  EXPECT_TRUE(look.node_visible[m->FindNode("head")]);
  EXPECT_NEAR(look.scale.z(), 1.9 / 1.75, 1e-12);
  EXPECT_NEAR(look.scale.x(), 1.2, 1e-12);
  app.hat = true;
  app.hat_colour = {0, 1, 0};
  look = PersonLook(*m, app);
  EXPECT_TRUE(look.node_visible[m->FindNode("hat")]);
  EXPECT_EQ(look.material_rgb[m->FindMaterial("hat")], (Rgb{0, 1, 0}));
  // Short sleeves, no backpack and no hair unless the appearance says so.
  EXPECT_EQ(look.material_rgb[m->FindMaterial("sleeves")], look.material_rgb[m->FindMaterial("skin")]);
  EXPECT_FALSE(look.node_visible[m->FindNode("bag")]);
  EXPECT_FALSE(look.node_visible[m->FindNode("hair")]);
  app.long_sleeves = true;
  app.bag = true;
  app.bag_colour = {0, 0, 1};
  app.hair = true;
  app.hair_colour = {0.5, 0.25, 0};
  app.shoes = {1, 0, 0};
  look = PersonLook(*m, app);
  EXPECT_EQ(look.material_rgb[m->FindMaterial("sleeves")], (Rgb{1, 1, 1}));  // the shirt's
  EXPECT_TRUE(look.node_visible[m->FindNode("bag")]);
  EXPECT_EQ(look.material_rgb[m->FindMaterial("bag")], (Rgb{0, 0, 1}));
  EXPECT_TRUE(look.node_visible[m->FindNode("hair")]);
  EXPECT_EQ(look.material_rgb[m->FindMaterial("hair")], (Rgb{0.5f, 0.25f, 0}));
  EXPECT_EQ(look.material_rgb[m->FindMaterial("shoes")], (Rgb{1, 0, 0}));

  ModelHandle car = LoadModel(kScenes + "/car.gltf");
  app.body = {0, 0, 1};
  EXPECT_EQ(VehicleLook(*car, app).material_rgb[car->FindMaterial("body")], (Rgb{0, 0, 1}));
}

}  // namespace
}  // namespace skytrack::sim::assets

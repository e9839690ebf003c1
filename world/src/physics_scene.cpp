#include "physics_scene.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <box2d/box2d.h>

namespace speedy::world::detail {

namespace {

// Collision categories: the robot collides with solids and overlaps sensors; sonar rays see only
// fixtures that carry kCategorySonarEcho.
constexpr std::uint16_t kCategoryRobot = 0x1;
constexpr std::uint16_t kCategorySolid = 0x2;
constexpr std::uint16_t kCategorySonarEcho = 0x4;
constexpr std::uint16_t kCategorySensor = 0x8;

b2Vec2 toUnits(Point2 point) {
  return {static_cast<float>(point.x_mm / kMmPerUnit), static_cast<float>(point.y_mm / kMmPerUnit)};
}

constexpr double kDegToRad = std::numbers::pi / 180.0;

b2PolygonShape boxShape(const OrientedBox& box) {
  b2PolygonShape shape;
  shape.SetAsBox(static_cast<float>(box.length_mm / 2.0 / kMmPerUnit),
                 static_cast<float>(box.width_mm / 2.0 / kMmPerUnit), toUnits(box.center),
                 static_cast<float>(box.heading_deg * kDegToRad));
  return shape;
}

ShapeTag tagOf(b2Fixture* fixture) {
  return static_cast<ShapeTag>(fixture->GetUserData().pointer);
}

// Keeps the nearest sonar-visible hit; clipping the ray at each hit lets the tree prune the rest.
class NearestEchoCallback final : public b2RayCastCallback {
 public:
  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float fraction) override {
    if ((fixture->GetFilterData().categoryBits & kCategorySonarEcho) == 0) return -1.0f;
    nearest_fraction = fraction;
    return fraction;
  }
  float nearest_fraction = -1.0f;
};

}  // namespace

struct PhysicsScene::Box2dState {
  b2World world{b2Vec2(0.0f, 0.0f)};
  b2Body* statics = nullptr;
  b2Body* robot = nullptr;
  int velocity_iterations = 4;
  int position_iterations = 2;
};

PhysicsScene::PhysicsScene(int velocity_iterations, int position_iterations)
    : box2d_(std::make_unique<Box2dState>()) {
  box2d_->velocity_iterations = velocity_iterations;
  box2d_->position_iterations = position_iterations;
  // One slow body among statics: no sleeping (it would freeze a stalled robot's contacts) and no
  // continuous collision (it moves at most a few mm per step, far below any wall's reach).
  box2d_->world.SetAllowSleeping(false);
  box2d_->world.SetContinuousPhysics(false);
  b2BodyDef statics_def;
  statics_def.type = b2_staticBody;
  box2d_->statics = box2d_->world.CreateBody(&statics_def);
}

PhysicsScene::~PhysicsScene() = default;

void PhysicsScene::addWall(const Segment& wall) {
  b2EdgeShape shape;
  shape.SetTwoSided(toUnits(wall.a), toUnits(wall.b));
  b2FixtureDef def;
  def.shape = &shape;
  def.filter.categoryBits = kCategorySolid | kCategorySonarEcho;
  def.filter.maskBits = kCategoryRobot;
  def.userData.pointer = static_cast<std::uintptr_t>(ShapeTag::kWall);
  box2d_->statics->CreateFixture(&def);
}

void PhysicsScene::addSolidBox(const OrientedBox& box, ShapeTag tag, bool sonar_visible) {
  const b2PolygonShape shape = boxShape(box);
  b2FixtureDef def;
  def.shape = &shape;
  def.filter.categoryBits = kCategorySolid | (sonar_visible ? kCategorySonarEcho : 0);
  def.filter.maskBits = kCategoryRobot;
  def.userData.pointer = static_cast<std::uintptr_t>(tag);
  box2d_->statics->CreateFixture(&def);
}

void PhysicsScene::addSensorBox(const OrientedBox& box, ShapeTag tag) {
  const b2PolygonShape shape = boxShape(box);
  b2FixtureDef def;
  def.shape = &shape;
  def.isSensor = true;
  def.filter.categoryBits = kCategorySensor;
  def.filter.maskBits = kCategoryRobot;
  def.userData.pointer = static_cast<std::uintptr_t>(tag);
  box2d_->statics->CreateFixture(&def);
}

void PhysicsScene::createRobot(std::span<const Point2> polygon_mm, double mass_kg, double friction,
                               const BodyState& initial) {
  if (box2d_->robot != nullptr) throw std::logic_error("PhysicsScene: robot created twice");
  if (polygon_mm.size() < 3 || polygon_mm.size() > b2_maxPolygonVertices) {
    throw std::invalid_argument("PhysicsScene: robot polygon needs 3 to 8 vertices");
  }
  std::vector<b2Vec2> vertices;
  for (const Point2 vertex : polygon_mm) vertices.push_back(toUnits(vertex));
  b2PolygonShape shape;
  shape.Set(vertices.data(), static_cast<int>(vertices.size()));
  b2MassData unit_density;
  shape.ComputeMass(&unit_density, 1.0f);

  b2BodyDef body_def;
  body_def.type = b2_dynamicBody;
  box2d_->robot = box2d_->world.CreateBody(&body_def);
  b2FixtureDef def;
  def.shape = &shape;
  def.density = static_cast<float>(mass_kg / unit_density.mass);
  def.friction = static_cast<float>(friction);
  def.restitution = 0.0f;
  def.filter.categoryBits = kCategoryRobot;
  def.filter.maskBits = kCategorySolid | kCategorySensor;
  def.userData.pointer = static_cast<std::uintptr_t>(ShapeTag::kRobot);
  box2d_->robot->CreateFixture(&def);
  setRobotState(initial);
}

BodyState PhysicsScene::robotState() const {
  const b2Body& body = *box2d_->robot;
  const b2Vec2 position = body.GetPosition();
  const b2Vec2 velocity = body.GetLinearVelocity();
  return {position.x * kMmPerUnit, position.y * kMmPerUnit, body.GetAngle(),
          velocity.x * kMmPerUnit, velocity.y * kMmPerUnit, body.GetAngularVelocity()};
}

double PhysicsScene::robotMassKg() const { return box2d_->robot->GetMass(); }

double PhysicsScene::robotInertiaKgMm2() const {
  return box2d_->robot->GetInertia() * kMmPerUnit * kMmPerUnit;
}

void PhysicsScene::setRobotVelocity(double vx_mm_s, double vy_mm_s, double omega_rad_s) {
  box2d_->robot->SetLinearVelocity(
      {static_cast<float>(vx_mm_s / kMmPerUnit), static_cast<float>(vy_mm_s / kMmPerUnit)});
  box2d_->robot->SetAngularVelocity(static_cast<float>(omega_rad_s));
}

void PhysicsScene::setRobotState(const BodyState& state) {
  box2d_->robot->SetTransform(toUnits({state.x_mm, state.y_mm}),
                              static_cast<float>(state.angle_rad));
  setRobotVelocity(state.vx_mm_s, state.vy_mm_s, state.omega_rad_s);
}

void PhysicsScene::step(double dt_s) {
  box2d_->world.Step(static_cast<float>(dt_s), box2d_->velocity_iterations,
                     box2d_->position_iterations);
}

double PhysicsScene::castSonarRay(Point2 from, Point2 to) const {
  NearestEchoCallback callback;
  box2d_->world.RayCast(&callback, toUnits(from), toUnits(to));
  if (callback.nearest_fraction < 0.0f) return -1.0;
  return callback.nearest_fraction * std::hypot(to.x_mm - from.x_mm, to.y_mm - from.y_mm);
}

bool PhysicsScene::robotTouches(ShapeTag tag) const {
  for (const b2ContactEdge* edge = box2d_->robot->GetContactList(); edge != nullptr;
       edge = edge->next) {
    if (!edge->contact->IsTouching()) continue;
    // The other body holds every static fixture: the contact's own fixture says which one.
    b2Fixture* a = edge->contact->GetFixtureA();
    b2Fixture* b = edge->contact->GetFixtureB();
    b2Fixture* other = a->GetBody() == box2d_->robot ? b : a;
    if (tagOf(other) == tag) return true;
  }
  return false;
}

}  // namespace speedy::world::detail

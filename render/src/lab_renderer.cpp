#include "speedy/render/lab_renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "floor_light_field.hpp"
#include "id_image_truth.hpp"
#include "image_effects.hpp"
#include "light_sources.hpp"
#include "scene_mesh.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::render {

namespace {

// The plain lab light: ambient plus one directional light from above and a little to one side
// (kRoomLightDirection). The ambient term is chosen so that ambient + diffuse * cos = 1 for a
// horizontal surface, which then shows exactly its own colour; vertical faces get 0.73 .. 0.86
// depending on which way they face.
constexpr double kDiffuse = 0.30;

// The scene shader. Faces are flat (one colour and normal per face), so nothing needs
// interpolating: the vertex shader lights each face and the fragment shader writes its colour.
constexpr const char* kSceneVertexShader = R"(
layout(location = 0) in vec3 a_position_mm;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in float a_object_id;
uniform mat4 u_clip_from_world;
invariant gl_Position;
#if defined(ID_PASS)
flat out float v_object_id;
#else
uniform vec3 u_light_direction;
uniform float u_ambient;
uniform float u_diffuse;
uniform vec3 u_gain;
flat out vec3 v_lit_color;
#endif
void main() {
  gl_Position = u_clip_from_world * vec4(a_position_mm, 1.0);
#if defined(ID_PASS)
  v_object_id = a_object_id;
#else
  float shade = u_ambient + u_diffuse * max(dot(a_normal, u_light_direction), 0.0);
  v_lit_color = a_color * (shade * u_gain);
#endif
}
)";

constexpr const char* kSceneFragmentShader = R"(
flat in vec3 v_lit_color;
layout(location = 0) out vec4 o_color;
void main() {
  o_color = vec4(v_lit_color, 1.0);
}
)";

constexpr const char* kIdFragmentShader = R"(
flat in float v_object_id;
layout(location = 0) out vec4 o_color;
void main() {
  o_color = vec4(v_object_id / 255.0, 0.0, 0.0, 1.0);
}
)";

// The floor light decal (floor_light_field.hpp): half the light factor per vertex, interpolated.
constexpr const char* kDecalVertexShader = R"(
layout(location = 0) in vec3 a_position_mm;
layout(location = 1) in vec3 a_half_factor;
uniform mat4 u_clip_from_world;
out vec3 v_half_factor;
void main() {
  gl_Position = u_clip_from_world * vec4(a_position_mm, 1.0);
  v_half_factor = a_half_factor;
}
)";

constexpr const char* kDecalFragmentShader = R"(
in vec3 v_half_factor;
layout(location = 0) out vec4 o_color;
void main() {
  o_color = vec4(v_half_factor, 1.0);
}
)";

// The glossy floor's highlight of the lamp (SceneRealism::floor_gloss): Blinn-Phong, per pixel,
// seen from the camera, added to what lies flat on the floor over a square around its peak.
constexpr const char* kFloorDecalVertexShader = R"(
layout(location = 0) in vec2 a_corner;
uniform mat4 u_clip_from_world;
uniform vec2 u_min_mm;
uniform vec2 u_max_mm;
uniform float u_z_mm;
out vec2 v_floor_mm;
void main() {
  v_floor_mm = mix(u_min_mm, u_max_mm, a_corner * 0.5 + 0.5);
  gl_Position = u_clip_from_world * vec4(v_floor_mm, u_z_mm, 1.0);
}
)";

constexpr const char* kHighlightFragmentShader = R"(
in vec2 v_floor_mm;
uniform vec3 u_camera_mm;
uniform vec3 u_lamp_mm;
uniform vec3 u_lamp_axis;
uniform vec2 u_lamp_cone;  // cos of the outer and the inner cone
uniform vec3 u_specular;   // the highlight's peak, per channel
uniform float u_shininess;
layout(location = 0) out vec4 o_color;
void main() {
  vec3 point = vec3(v_floor_mm, 0.0);
  vec3 to_lamp = normalize(u_lamp_mm - point);
  vec3 halfway = normalize(to_lamp + normalize(u_camera_mm - point));
  float cone = smoothstep(u_lamp_cone.x, u_lamp_cone.y, dot(-to_lamp, u_lamp_axis));
  o_color = vec4(u_specular * (cone * pow(max(halfway.z, 0.0), u_shininess)), 1.0);
}
)";

// The robot's own shadow (SceneRealism::robot_shadow_darkness): a soft capsule on the floor from
// below the robot to where its top's shadow falls, a multiplicative decal like the light field.
constexpr const char* kRobotShadowFragmentShader = R"(
in vec2 v_floor_mm;
uniform vec2 u_from_mm;
uniform vec2 u_to_mm;
uniform float u_radius_mm;
uniform float u_penumbra_mm;
uniform float u_darkness;
layout(location = 0) out vec4 o_color;
void main() {
  vec2 along = u_to_mm - u_from_mm;
  float t = clamp(dot(v_floor_mm - u_from_mm, along) / max(dot(along, along), 1e-6), 0.0, 1.0);
  float outside_mm = length(v_floor_mm - (u_from_mm + t * along)) - u_radius_mm;
  float transmission =
      1.0 - u_darkness * (1.0 - smoothstep(-u_penumbra_mm, u_penumbra_mm, outside_mm));
  o_color = vec4(vec3(0.5 * transmission), 1.0);
}
)";

// The robot as its shadow sees it: a disc of this radius (a Pioneer's body is 455 x 381 mm) up to
// the camera's height, the highest thing on it. The shadow's soft edge: a base plus a share of
// its length (the farther the top's shadow falls, the softer).
constexpr double kRobotShadowRadiusMm = 210.0;
constexpr double kRobotShadowPenumbraBaseMm = 50.0;
constexpr double kRobotShadowPenumbraPerLength = 0.15;
// A lamp lower than this above the robot's top casts no shadow of it (the projection diverges).
constexpr double kMinLampAboveRobotMm = 100.0;

// LP_NUM_THREADS must be in the environment before llvmpipe's screen is created, i.e. before the
// first context of the process; once is enough.
void keepLlvmpipeOnCallingThread() {
  static std::once_flag once;
  std::call_once(once, [] { setenv("LP_NUM_THREADS", "0", 0); });
}

GLuint compileShader(GLenum type, const std::string& source) {
  const GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    glDeleteShader(shader);
    throw RenderError(fmt::format("shader compilation failed: {}", log));
  }
  return shader;
}

GLuint linkProgram(const std::string& defines, const char* vertex_source,
                   const char* fragment_source) {
  const std::string header = "#version 330 core\n" + defines;
  const GLuint vertex = compileShader(GL_VERTEX_SHADER, header + vertex_source);
  const GLuint fragment = compileShader(GL_FRAGMENT_SHADER, header + fragment_source);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vertex);
  glAttachShader(program, fragment);
  glLinkProgram(program);
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    glDeleteProgram(program);
    throw RenderError(fmt::format("shader link failed: {}", log));
  }
  return program;
}

// Depth range of the render, millimetres from the camera.
constexpr double kNearClipMm = 20.0;
constexpr double kFarClipMm = 30000.0;
// The highlight's square: marched out from its peak in these steps, no farther than the limit,
// until the highlight is below this many 8-bit levels.
constexpr double kHighlightStepMm = 25.0;
constexpr double kMaxHighlightReachMm = 4000.0;
constexpr double kHighlightNegligibleLevels = 0.5;

// Floor area (mm^2) each pixel covers: the quadrilateral between the floor points of its four
// corners (0 where a corner is at or above the horizon).
cv::Mat floorAreaPerPixel(const robot::CameraModel& camera) {
  const int width = camera.intrinsics().width_px;
  const int height = camera.intrinsics().height_px;
  // The floor point of each pixel corner; NaN above the horizon.
  std::vector<Eigen::Vector2d> corners(static_cast<std::size_t>(width + 1) * (height + 1));
  for (int v = 0; v <= height; ++v) {
    for (int u = 0; u <= width; ++u) {
      const std::optional<Eigen::Vector2d> floor = camera.floorPointAt({u - 0.5, v - 0.5});
      corners[static_cast<std::size_t>(v) * (width + 1) + u] =
          floor.value_or(Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
  }
  cv::Mat area(height, width, CV_64FC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::size_t top = static_cast<std::size_t>(v) * (width + 1) + u;
      const std::size_t bottom = top + width + 1;
      const Eigen::Vector2d quad[4] = {corners[top], corners[top + 1], corners[bottom + 1],
                                       corners[bottom]};
      double twice_area = 0.0;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d& a = quad[k];
        const Eigen::Vector2d& b = quad[(k + 1) % 4];
        twice_area += a.x() * b.y() - b.x() * a.y();
      }
      area.at<double>(v, u) = std::isfinite(twice_area) ? std::abs(twice_area) / 2.0 : 0.0;
    }
  }
  return area;
}

// What OpenGL renders: the camera itself, or, when its lens distorts, a pinhole with the same
// mount and principal point whose focal length is shortened until its image holds every ray the
// lens brings onto the image (the frame is then resampled through the lens, LensResampling).
robot::CameraModel pinholeRendering(const robot::CameraModel& camera) {
  if (camera.distortion().isZero()) return camera;
  robot::CameraIntrinsics pinhole = camera.intrinsics();
  const double w = pinhole.width_px;
  const double h = pinhole.height_px;
  // The largest scale of the focal lengths at which each border pixel's ray stays in the frame.
  double scale = 1.0;
  const auto fit = [&](double u, double v) {
    const Eigen::Vector2d ideal = camera.normalisedFromPixel({u, v});
    const double room_x = ideal.x() < 0.0 ? pinhole.cx_px + 0.5 : w - 0.5 - pinhole.cx_px;
    const double room_y = ideal.y() < 0.0 ? pinhole.cy_px + 0.5 : h - 0.5 - pinhole.cy_px;
    if (ideal.x() != 0.0) scale = std::min(scale, room_x / std::abs(pinhole.fx_px * ideal.x()));
    if (ideal.y() != 0.0) scale = std::min(scale, room_y / std::abs(pinhole.fy_px * ideal.y()));
  };
  for (int u = 0; u <= pinhole.width_px; ++u) {
    fit(u - 0.5, -0.5);
    fit(u - 0.5, h - 0.5);
  }
  for (int v = 0; v <= pinhole.height_px; ++v) {
    fit(-0.5, v - 0.5);
    fit(w - 0.5, v - 0.5);
  }
  // A pixel's margin for the bilinear resampling at the border.
  scale *= 1.0 - 1.0 / std::min(w, h);
  pinhole.fx_px *= scale;
  pinhole.fy_px *= scale;
  return robot::CameraModel({pinhole, robot::LensDistortion{}, camera.mount()});
}

// The convex hull of `points` (Andrew's monotone chain), counter-clockwise, without collinear
// corners.
std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (points.size() < 3) return points;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0.0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Whether two cameras are the same, field for field (what the renderer builds from a camera
// depends on nothing else).
bool sameCamera(const robot::CameraParams& a, const robot::CameraParams& b) {
  const robot::CameraIntrinsics& ai = a.intrinsics;
  const robot::CameraIntrinsics& bi = b.intrinsics;
  const robot::LensDistortion& ad = a.distortion;
  const robot::LensDistortion& bd = b.distortion;
  const robot::CameraMount& am = a.mount;
  const robot::CameraMount& bm = b.mount;
  return ai.width_px == bi.width_px && ai.height_px == bi.height_px && ai.fx_px == bi.fx_px &&
         ai.fy_px == bi.fy_px && ai.cx_px == bi.cx_px && ai.cy_px == bi.cy_px && ad.k1 == bd.k1 &&
         ad.k2 == bd.k2 && ad.p1 == bd.p1 && ad.p2 == bd.p2 && ad.k3 == bd.k3 &&
         am.ahead_of_centre_mm == bm.ahead_of_centre_mm && am.lateral_mm == bm.lateral_mm &&
         am.height_mm == bm.height_mm && am.tilt_down_deg == bm.tilt_down_deg &&
         am.yaw_deg == bm.yaw_deg && am.roll_deg == bm.roll_deg;
}

}  // namespace

struct LabRenderer::Impl {
  world::LabMap map;
  robot::CameraModel camera;
  // What OpenGL renders (pinholeRendering); the same as `camera` without lens distortion.
  robot::CameraModel pinhole;
  // With lens distortion: for each image pixel, where in the pinhole frame its ray lies
  // (cv::remap's float maps, for the ids' nearest pixel, and the image's bilinear resampling
  // through them, built once per camera); empty otherwise.
  cv::Mat lens_map_x, lens_map_y;
  std::optional<FixedRemap> lens_remap;
  int width_px = 0;
  int height_px = 0;
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> context_buffer;  // OSMesa's colour buffer; frames are read back instead
  GLuint scene_vertex_array = 0;
  GLuint scene_vertex_buffer = 0;
  std::vector<SceneObject> scene_objects;
  // This frame's objects in view, as glMultiDrawArrays wants them (capacity kept between frames).
  std::vector<GLint> visible_first;
  std::vector<GLsizei> visible_count;
  GLuint scene_program = 0;
  GLint scene_clip_from_world = -1;
  GLint scene_gain = -1;
  GLuint id_program = 0;
  GLint id_clip_from_world = -1;
  GLuint decal_program = 0;
  GLint decal_clip_from_world = -1;
  GLuint decal_vertex_array = 0;
  GLuint decal_vertex_buffer = 0;
  GLuint decal_index_buffer = 0;
  FloorLightField light_field;
  bool light_field_valid = false;
  Lighting light_field_lighting;  // what light_field was built for
  // This frame's ranges of light_field's index buffer in view (capacity kept between frames).
  std::vector<GLsizei> light_field_counts;
  std::vector<const void*> light_field_offsets;
  // A circle on the floor containing everything the rendered frame can see (the view is the
  // pyramid from the camera down to the floor's view footprint), centred at view_center_robot_mm
  // in the robot frame; radius +infinity when the view reaches the horizon.
  Eigen::Vector2d view_center_robot_mm = Eigen::Vector2d::Zero();
  double view_radius_mm = 0.0;
  double view_center_mm[2] = {};  // this frame's, in the map frame
  // Tighter than the circle: the view pyramid seen from above is the convex hull of the lens's
  // floor point and the view's floor footprint (every ray runs down to the floor), counter-
  // clockwise in the robot frame; empty when the view reaches the horizon. This frame's hull in
  // the map frame: its corners and each edge's outward unit normal.
  std::vector<Eigen::Vector2d> view_hull_robot_mm;
  std::vector<Eigen::Vector2d> view_hull_mm;
  std::vector<Eigen::Vector2d> view_hull_normals;
  cv::Mat pixel_area_mm2;  // CV_64FC1: the floor each image pixel covers
  double green_area_mm2 = 0.0;
  cv::Mat read_back_bgra;  // CV_8UC4, reused
  cv::Mat ids, pinhole_ids;
  SensorNoise sensor_noise;
  GaussianLensBlur lens_blur;
  float clip_from_world[16] = {};
  SceneRealism realism;
  // The glossy floor's highlight.
  GLuint highlight_program = 0;
  GLint highlight_clip_from_world = -1;
  GLint highlight_min = -1;
  GLint highlight_max = -1;
  GLint highlight_camera = -1;
  GLint highlight_lamp = -1;
  GLint highlight_lamp_axis = -1;
  GLint highlight_lamp_cone = -1;
  GLint highlight_specular = -1;
  GLint highlight_shininess = -1;
  GLuint square_vertex_array = 0;  // a unit square (-1..1), for the highlight and the shadow
  GLuint square_vertex_buffer = 0;
  GLuint robot_shadow_program = 0;
  GLint robot_shadow_clip_from_world = -1;
  GLint robot_shadow_min = -1;
  GLint robot_shadow_max = -1;
  GLint robot_shadow_from = -1;
  GLint robot_shadow_to = -1;
  GLint robot_shadow_penumbra = -1;
  GLint robot_shadow_darkness_uniform = -1;
  SpotLamp lamp{};                 // the light field's lighting's lamp
  double camera_world_mm[3] = {};  // this frame's lens position, map frame

  Impl(const world::LabMap& lab, const robot::CameraModel& model, const SceneRealism& scene)
      : map(lab),
        camera(model),
        pinhole(pinholeRendering(model)),
        width_px(model.intrinsics().width_px),
        height_px(model.intrinsics().height_px),
        realism(scene) {}

  ~Impl() {
    if (context == nullptr) {
      return;
    }
    // The context's GL objects go with it.
    if (OSMesaGetCurrentContext() == context) {
      OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    }
    OSMesaDestroyContext(context);
  }

  void makeCurrent() {
    if (OSMesaGetCurrentContext() == context) {
      return;
    }
    if (!OSMesaMakeCurrent(context, context_buffer.data(), GL_UNSIGNED_BYTE, width_px, height_px)) {
      throw RenderError(
          fmt::format("OSMesa could not bind a {}x{} frame buffer", width_px, height_px));
    }
  }

  void createContext() {
    keepLlvmpipeOnCallingThread();
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_BGRA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_STENCIL_BITS,
                              0,
                              OSMESA_ACCUM_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (context == nullptr) {
      throw RenderError(
          "OSMesa could not create an OpenGL 3.3 core context (is Mesa's libOSMesa with llvmpipe "
          "installed?)");
    }
    // robot::CameraModel has refused sizes of no pixels; OSMesa's refusal is still reported.
    context_buffer.assign(static_cast<std::size_t>(width_px) * height_px * 4, 0);
    if (!OSMesaMakeCurrent(context, context_buffer.data(), GL_UNSIGNED_BYTE, width_px, height_px)) {
      throw RenderError(
          fmt::format("OSMesa could not make a {}x{} context current", width_px, height_px));
    }
    read_back_bgra.create(height_px, width_px, CV_8UC4);
  }

  // The scene of `map` with `realism` into the scene's vertex buffer; the light field is rebuilt
  // at the next frame that needs it.
  void uploadSceneMesh() {
    const SceneMesh mesh = buildSceneMesh(map, realism);
    const std::vector<SceneVertex>& vertices = mesh.vertices;
    scene_objects = mesh.objects;
    green_area_mm2 = mesh.green_area_mm2;
    visible_first.reserve(scene_objects.size());
    visible_count.reserve(scene_objects.size());
    glBindVertexArray(scene_vertex_array);
    glBindBuffer(GL_ARRAY_BUFFER, scene_vertex_buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(SceneVertex)),
                 vertices.data(), GL_STATIC_DRAW);
    light_field_valid = false;
  }

  void createBuffers() {
    glGenVertexArrays(1, &scene_vertex_array);
    glBindVertexArray(scene_vertex_array);
    glGenBuffers(1, &scene_vertex_buffer);
    glBindBuffer(GL_ARRAY_BUFFER, scene_vertex_buffer);
    const auto stride = static_cast<GLsizei>(sizeof(SceneVertex));
    auto attribute = [stride](GLuint location, GLint size, std::size_t offset) {
      glEnableVertexAttribArray(location);
      glVertexAttribPointer(location, size, GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<const void*>(offset));
    };
    attribute(0, 3, offsetof(SceneVertex, position_mm));
    attribute(1, 3, offsetof(SceneVertex, normal));
    attribute(2, 3, offsetof(SceneVertex, color));
    attribute(3, 1, offsetof(SceneVertex, object_id));

    glGenVertexArrays(1, &decal_vertex_array);
    glBindVertexArray(decal_vertex_array);
    glGenBuffers(1, &decal_vertex_buffer);
    glGenBuffers(1, &decal_index_buffer);
    glBindBuffer(GL_ARRAY_BUFFER, decal_vertex_buffer);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, decal_index_buffer);
    const auto decal_stride = static_cast<GLsizei>(sizeof(FloorLightField::Vertex));
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(
        0, 3, GL_FLOAT, GL_FALSE, decal_stride,
        reinterpret_cast<const void*>(offsetof(FloorLightField::Vertex, position_mm)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(
        1, 3, GL_FLOAT, GL_FALSE, decal_stride,
        reinterpret_cast<const void*>(offsetof(FloorLightField::Vertex, half_factor)));

    const float square[] = {-1.0f, -1.0f, 1.0f, -1.0f, 1.0f,  1.0f,
                            -1.0f, -1.0f, 1.0f, 1.0f,  -1.0f, 1.0f};
    glGenVertexArrays(1, &square_vertex_array);
    glBindVertexArray(square_vertex_array);
    glGenBuffers(1, &square_vertex_buffer);
    glBindBuffer(GL_ARRAY_BUFFER, square_vertex_buffer);
    glBufferData(GL_ARRAY_BUFFER, sizeof(square), square, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    glBindVertexArray(scene_vertex_array);
  }

  void buildPrograms() {
    double norm = 0.0;
    for (double component : kRoomLightDirection) {
      norm += component * component;
    }
    norm = std::sqrt(norm);
    const auto ambient = static_cast<float>(1.0 - kDiffuse * kRoomLightDirection[2] / norm);
    scene_program = linkProgram("", kSceneVertexShader, kSceneFragmentShader);
    scene_clip_from_world = glGetUniformLocation(scene_program, "u_clip_from_world");
    scene_gain = glGetUniformLocation(scene_program, "u_gain");
    glUseProgram(scene_program);
    glUniform3f(glGetUniformLocation(scene_program, "u_light_direction"),
                static_cast<float>(kRoomLightDirection[0] / norm),
                static_cast<float>(kRoomLightDirection[1] / norm),
                static_cast<float>(kRoomLightDirection[2] / norm));
    glUniform1f(glGetUniformLocation(scene_program, "u_ambient"), ambient);
    glUniform1f(glGetUniformLocation(scene_program, "u_diffuse"), static_cast<float>(kDiffuse));

    id_program = linkProgram("#define ID_PASS 1\n", kSceneVertexShader, kIdFragmentShader);
    id_clip_from_world = glGetUniformLocation(id_program, "u_clip_from_world");
    decal_program = linkProgram("", kDecalVertexShader, kDecalFragmentShader);
    decal_clip_from_world = glGetUniformLocation(decal_program, "u_clip_from_world");
  }

  // The programs of the scene's floor decals (compiled when a scene first needs them) and their
  // uniforms that come from the scene.
  void buildRealismPrograms() {
    if (realism.floor_gloss > 0.0 && highlight_program == 0) {
      highlight_program = linkProgram("", kFloorDecalVertexShader, kHighlightFragmentShader);
      highlight_clip_from_world = glGetUniformLocation(highlight_program, "u_clip_from_world");
      highlight_min = glGetUniformLocation(highlight_program, "u_min_mm");
      highlight_max = glGetUniformLocation(highlight_program, "u_max_mm");
      highlight_camera = glGetUniformLocation(highlight_program, "u_camera_mm");
      highlight_lamp = glGetUniformLocation(highlight_program, "u_lamp_mm");
      highlight_lamp_axis = glGetUniformLocation(highlight_program, "u_lamp_axis");
      highlight_lamp_cone = glGetUniformLocation(highlight_program, "u_lamp_cone");
      highlight_specular = glGetUniformLocation(highlight_program, "u_specular");
      highlight_shininess = glGetUniformLocation(highlight_program, "u_shininess");
      glUseProgram(highlight_program);
      glUniform1f(glGetUniformLocation(highlight_program, "u_z_mm"),
                  static_cast<float>(kLightFieldZMm));
    }
    if (highlight_program != 0) {
      glUseProgram(highlight_program);
      glUniform1f(highlight_shininess, static_cast<float>(realism.floor_shininess));
    }
    if (realism.robot_shadow_darkness > 0.0 && robot_shadow_program == 0) {
      robot_shadow_program = linkProgram("", kFloorDecalVertexShader, kRobotShadowFragmentShader);
      robot_shadow_clip_from_world =
          glGetUniformLocation(robot_shadow_program, "u_clip_from_world");
      robot_shadow_min = glGetUniformLocation(robot_shadow_program, "u_min_mm");
      robot_shadow_max = glGetUniformLocation(robot_shadow_program, "u_max_mm");
      robot_shadow_from = glGetUniformLocation(robot_shadow_program, "u_from_mm");
      robot_shadow_to = glGetUniformLocation(robot_shadow_program, "u_to_mm");
      robot_shadow_penumbra = glGetUniformLocation(robot_shadow_program, "u_penumbra_mm");
      robot_shadow_darkness_uniform = glGetUniformLocation(robot_shadow_program, "u_darkness");
      glUseProgram(robot_shadow_program);
      glUniform1f(glGetUniformLocation(robot_shadow_program, "u_z_mm"),
                  static_cast<float>(kLightFieldZMm));
      glUniform1f(glGetUniformLocation(robot_shadow_program, "u_radius_mm"),
                  static_cast<float>(kRobotShadowRadiusMm));
    }
    if (robot_shadow_program != 0) {
      glUseProgram(robot_shadow_program);
      glUniform1f(robot_shadow_darkness_uniform, static_cast<float>(realism.robot_shadow_darkness));
    }
  }

  void setUpState() {
    glViewport(0, 0, width_px, height_px);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_CULL_FACE);
    // The projection flips the image's y (so that glReadPixels' first row is the image's top),
    // which turns counter-clockwise faces clockwise on screen.
    glFrontFace(GL_CW);
    glCullFace(GL_BACK);
    // The decal multiplies what is under it by twice its colour: dst * src + src * dst.
    glBlendFunc(GL_DST_COLOR, GL_SRC_COLOR);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    const GLenum error = glGetError();
    if (error != GL_NO_ERROR) {
      throw RenderError(fmt::format("OpenGL set-up failed with error 0x{:x}", error));
    }
  }

  // What depends on the camera alone: the floor each pixel covers, the view, the lens's maps; the
  // frame buffers when the image size changes (the context is already current then).
  void applyCamera(const robot::CameraModel& model) {
    camera = model;
    pinhole = pinholeRendering(model);
    if (context != nullptr &&
        (model.intrinsics().width_px != width_px || model.intrinsics().height_px != height_px)) {
      width_px = model.intrinsics().width_px;
      height_px = model.intrinsics().height_px;
      context_buffer.assign(static_cast<std::size_t>(width_px) * height_px * 4, 0);
      if (!OSMesaMakeCurrent(context, context_buffer.data(), GL_UNSIGNED_BYTE, width_px,
                             height_px)) {
        throw RenderError(
            fmt::format("OSMesa could not bind a {}x{} frame buffer", width_px, height_px));
      }
      read_back_bgra.create(height_px, width_px, CV_8UC4);
      glViewport(0, 0, width_px, height_px);
    }
    pixel_area_mm2 = floorAreaPerPixel(camera);
    computeViewFootprint();
    computeLensMaps();
  }

  // The view's bounding circle (see view_radius_mm), from the rays of the rendered frame's border:
  // its floor footprint, and the camera's own floor point (the pyramid's apex, seen from above).
  void computeViewFootprint() {
    view_hull_robot_mm.clear();
    const robot::CameraIntrinsics& in = pinhole.intrinsics();
    std::vector<Eigen::Vector2d> points{pinhole.lensPositionMm().head<2>()};
    const auto add = [&](double u, double v) {
      const std::optional<Eigen::Vector2d> floor = pinhole.floorPointAt({u, v});
      if (!floor) return false;
      points.push_back(*floor);
      return true;
    };
    // A pinhole's border is straight on the floor too: its corners bound the footprint.
    for (const double u : {-0.5, in.width_px - 0.5}) {
      for (const double v : {-0.5, in.height_px - 0.5}) {
        if (!add(u, v)) {
          view_radius_mm = std::numeric_limits<double>::infinity();
          return;
        }
      }
    }
    Eigen::Vector2d low = points.front();
    Eigen::Vector2d high = points.front();
    for (const Eigen::Vector2d& point : points) {
      low = low.cwiseMin(point);
      high = high.cwiseMax(point);
    }
    view_center_robot_mm = (low + high) / 2.0;
    view_radius_mm = 0.0;
    for (const Eigen::Vector2d& point : points) {
      view_radius_mm = std::max(view_radius_mm, (point - view_center_robot_mm).norm());
    }
    view_hull_robot_mm = convexHull(points);
  }

  // Whether a disc of `radius_mm` about `center` may meet the view: within the bounding circle
  // and within `radius_mm` of every edge line of the view's hull (a superset of the discs that
  // meet the hull, so nothing in view is ever left out).
  bool mayBeInView(double center_x_mm, double center_y_mm, double radius_mm) const {
    if (std::hypot(center_x_mm - view_center_mm[0], center_y_mm - view_center_mm[1]) >
        view_radius_mm + radius_mm) {
      return false;
    }
    for (std::size_t i = 0; i < view_hull_mm.size(); ++i) {
      const Eigen::Vector2d& corner = view_hull_mm[i];
      const Eigen::Vector2d& normal = view_hull_normals[i];
      if (normal.x() * (center_x_mm - corner.x()) + normal.y() * (center_y_mm - corner.y()) >
          radius_mm) {
        return false;
      }
    }
    return true;
  }

  // For a distorting lens: each image pixel's position in the pinhole frame.
  void computeLensMaps() {
    if (camera.distortion().isZero()) {
      lens_map_x.release();
      lens_map_y.release();
      lens_remap.reset();
      return;
    }
    lens_map_x.create(height_px, width_px, CV_32FC1);
    lens_map_y.create(height_px, width_px, CV_32FC1);
    const robot::CameraIntrinsics& in = pinhole.intrinsics();
    for (int v = 0; v < height_px; ++v) {
      for (int u = 0; u < width_px; ++u) {
        const Eigen::Vector2d ideal = camera.normalisedFromPixel({u, v});
        lens_map_x.at<float>(v, u) = static_cast<float>(in.cx_px + in.fx_px * ideal.x());
        lens_map_y.at<float>(v, u) = static_cast<float>(in.cy_px + in.fy_px * ideal.y());
      }
    }
    lens_remap.emplace(lens_map_x, lens_map_y);
  }

  // clip = P * V * world, column-major for GL: V from the camera's pose on the robot at `pose`, P
  // from the rendered frame's intrinsics (robot::glClipFromCamera: the first row read back is the
  // image's top row).
  void updateClipFromWorld(const robot::Pose2D& pose) {
    Eigen::Isometry3d world_from_robot = Eigen::Isometry3d::Identity();
    const double heading_rad = robot::degToRad(pose.heading_deg);
    const double ch = std::cos(heading_rad);
    const double sh = std::sin(heading_rad);
    world_from_robot.linear() << ch, -sh, 0.0, sh, ch, 0.0, 0.0, 0.0, 1.0;
    world_from_robot.translation() << pose.x_mm, pose.y_mm, 0.0;
    const Eigen::Isometry3d world_from_camera = world_from_robot * pinhole.robotFromCamera();
    for (int i = 0; i < 3; ++i) {
      camera_world_mm[i] = world_from_camera.translation()[i];
    }
    const Eigen::Vector2d view_center =
        (world_from_robot *
         Eigen::Vector3d(view_center_robot_mm.x(), view_center_robot_mm.y(), 0.0))
            .head<2>();
    view_center_mm[0] = view_center.x();
    view_center_mm[1] = view_center.y();
    view_hull_mm.clear();
    view_hull_normals.clear();
    for (const Eigen::Vector2d& corner : view_hull_robot_mm) {
      view_hull_mm.push_back(
          (world_from_robot * Eigen::Vector3d(corner.x(), corner.y(), 0.0)).head<2>());
    }
    for (std::size_t i = 0; i < view_hull_mm.size(); ++i) {
      const Eigen::Vector2d edge = view_hull_mm[(i + 1) % view_hull_mm.size()] - view_hull_mm[i];
      // Counter-clockwise: the outside is to the right of each edge.
      view_hull_normals.push_back(Eigen::Vector2d(edge.y(), -edge.x()).normalized());
    }
    const Eigen::Matrix4f clip =
        (robot::glClipFromCamera(pinhole.intrinsics(), kNearClipMm, kFarClipMm) *
         world_from_camera.inverse().matrix())
            .cast<float>();
    std::copy(clip.data(), clip.data() + 16, clip_from_world);
  }

  // The objects whose bounding circles meet the view's (the rest cannot be seen).
  void selectVisibleObjects() {
    visible_first.clear();
    visible_count.clear();
    for (const SceneObject& object : scene_objects) {
      if (mayBeInView(object.center.x_mm, object.center.y_mm, object.radius_mm)) {
        visible_first.push_back(object.first_vertex);
        visible_count.push_back(object.vertex_count);
      }
    }
  }

  void drawVisibleObjects() {
    if (!visible_first.empty()) {
      glMultiDrawArrays(GL_TRIANGLES, visible_first.data(), visible_count.data(),
                        static_cast<GLsizei>(visible_first.size()));
    }
  }

  // The gain of the lighting: brightness times the white balance's channel gains (r, g, b).
  static std::array<double, 3> channelGains(const Lighting& lighting) {
    const double t = lighting.temperature_shift;
    return {lighting.brightness * (1.0 + 0.25 * t), lighting.brightness * (1.0 + 0.03 * t),
            lighting.brightness * (1.0 - 0.30 * t)};
  }

  void drawScene(const Lighting& lighting) {
    glUseProgram(scene_program);
    glUniformMatrix4fv(scene_clip_from_world, 1, GL_FALSE, clip_from_world);
    const std::array<double, 3> gain = channelGains(lighting);
    glUniform3f(scene_gain, static_cast<float>(gain[0]), static_cast<float>(gain[1]),
                static_cast<float>(gain[2]));
    // Under the room light the floor is one flat colour (the camera never sees above the horizon,
    // so every pixel no object covers is floor): clearing to it replaces drawing it, which would
    // cost as much as all the rest of the frame. The lamp and shadows on it are a decal, after.
    const world::RgbColor floor = scene_style::kFloorColor;
    glClearColor(static_cast<float>(std::min(1.0, floor.r / 255.0 * gain[0])),
                 static_cast<float>(std::min(1.0, floor.g / 255.0 * gain[1])),
                 static_cast<float>(std::min(1.0, floor.b / 255.0 * gain[2])), 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    drawVisibleObjects();
  }

  // The lamp's highlight on the glossy floor, seen from the camera (Blinn-Phong), added over
  // the square around its peak where it is at least half a level.
  void drawHighlight(const Lighting& lighting) {
    const double peak = realism.floor_gloss * lighting.spot_intensity * realism.lamp_power_scale;
    if (peak <= 0.0) {
      return;
    }
    const std::array<double, 3> gain = channelGains(lighting);
    const Eigen::Vector3d lamp_mm(lamp.position_mm[0], lamp.position_mm[1], lamp.position_mm[2]);
    const Eigen::Vector3d camera_mm(camera_world_mm[0], camera_world_mm[1], camera_world_mm[2]);
    const Eigen::Vector3d axis(lamp.direction[0], lamp.direction[1], lamp.direction[2]);
    const auto highlight = [&](double x_mm, double y_mm) {
      const Eigen::Vector3d point(x_mm, y_mm, 0.0);
      const Eigen::Vector3d to_lamp = (lamp_mm - point).normalized();
      const Eigen::Vector3d to_camera = (camera_mm - point).normalized();
      const double t = std::clamp(
          (-to_lamp.dot(axis) - lamp.cos_outer) / (lamp.cos_inner - lamp.cos_outer), 0.0, 1.0);
      const double cone = t * t * (3.0 - 2.0 * t);
      const double up = std::max(0.0, (to_lamp + to_camera).normalized().z());
      return peak * cone * std::pow(up, realism.floor_shininess);
    };
    // The mirror point of the lamp seen from the camera, then how far the highlight reaches from
    // it (marching out in eight directions), within the view.
    const double share = camera_mm.z() / (camera_mm.z() + lamp_mm.z());
    const double peak_x = camera_mm.x() + share * (lamp_mm.x() - camera_mm.x());
    const double peak_y = camera_mm.y() + share * (lamp_mm.y() - camera_mm.y());
    double low[2] = {peak_x, peak_y};
    double high[2] = {peak_x, peak_y};
    const double reach_limit_mm = std::min(view_radius_mm, kMaxHighlightReachMm);
    for (int k = 0; k < 8; ++k) {
      const double c = std::cos(k * std::numbers::pi / 4.0);
      const double s = std::sin(k * std::numbers::pi / 4.0);
      double reach_mm = 0.0;
      while (reach_mm < reach_limit_mm &&
             highlight(peak_x + reach_mm * c, peak_y + reach_mm * s) * 255.0 >=
                 kHighlightNegligibleLevels) {
        reach_mm += kHighlightStepMm;
      }
      low[0] = std::min(low[0], peak_x + reach_mm * c);
      low[1] = std::min(low[1], peak_y + reach_mm * s);
      high[0] = std::max(high[0], peak_x + reach_mm * c);
      high[1] = std::max(high[1], peak_y + reach_mm * s);
    }
    // The square, clipped to the view's bounding square.
    for (int i = 0; i < 2; ++i) {
      low[i] = std::max(low[i], view_center_mm[i] - view_radius_mm);
      high[i] = std::min(high[i], view_center_mm[i] + view_radius_mm);
    }
    if (high[0] <= low[0] || high[1] <= low[1]) {
      return;
    }
    glUseProgram(highlight_program);
    glUniformMatrix4fv(highlight_clip_from_world, 1, GL_FALSE, clip_from_world);
    glUniform2f(highlight_min, static_cast<float>(low[0]), static_cast<float>(low[1]));
    glUniform2f(highlight_max, static_cast<float>(high[0]), static_cast<float>(high[1]));
    glUniform3f(highlight_camera, static_cast<float>(camera_mm.x()),
                static_cast<float>(camera_mm.y()), static_cast<float>(camera_mm.z()));
    glUniform3f(highlight_lamp, static_cast<float>(lamp_mm.x()), static_cast<float>(lamp_mm.y()),
                static_cast<float>(lamp_mm.z()));
    glUniform3f(highlight_lamp_axis, static_cast<float>(axis.x()), static_cast<float>(axis.y()),
                static_cast<float>(axis.z()));
    glUniform2f(highlight_lamp_cone, static_cast<float>(lamp.cos_outer),
                static_cast<float>(lamp.cos_inner));
    glUniform3f(highlight_specular, static_cast<float>(peak * lamp.tint[0] * gain[0]),
                static_cast<float>(peak * lamp.tint[1] * gain[1]),
                static_cast<float>(peak * lamp.tint[2] * gain[2]));
    glBindVertexArray(square_vertex_array);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    glDepthMask(GL_FALSE);
    glDrawArrays(GL_TRIANGLES, 0, 6);
    glDepthMask(GL_TRUE);
    glBlendFunc(GL_DST_COLOR, GL_SRC_COLOR);
    glDisable(GL_BLEND);
    glBindVertexArray(scene_vertex_array);
  }

  // The robot's own shadow, from the lamp when it is on and higher than the robot, else from the
  // room's light: a capsule from below the robot's centre to where its top's shadow falls.
  void drawRobotShadow(const robot::Pose2D& pose, const Lighting& lighting) {
    const double top_mm = camera.mount().height_mm;
    world::Point2 to{pose.x_mm - kRoomLightDirection[0] / kRoomLightDirection[2] * top_mm,
                     pose.y_mm - kRoomLightDirection[1] / kRoomLightDirection[2] * top_mm};
    if (lighting.spot_intensity * realism.lamp_power_scale > 0.0 &&
        lamp.position_mm[2] > top_mm + kMinLampAboveRobotMm) {
      const double stretch = lamp.position_mm[2] / (lamp.position_mm[2] - top_mm);
      to = {lamp.position_mm[0] + (pose.x_mm - lamp.position_mm[0]) * stretch,
            lamp.position_mm[1] + (pose.y_mm - lamp.position_mm[1]) * stretch};
    }
    const double length_mm = std::hypot(to.x_mm - pose.x_mm, to.y_mm - pose.y_mm);
    const double penumbra_mm =
        kRobotShadowPenumbraBaseMm + kRobotShadowPenumbraPerLength * length_mm;
    const double reach_mm = kRobotShadowRadiusMm + penumbra_mm;
    glUseProgram(robot_shadow_program);
    glUniformMatrix4fv(robot_shadow_clip_from_world, 1, GL_FALSE, clip_from_world);
    glUniform2f(robot_shadow_min, static_cast<float>(std::min(pose.x_mm, to.x_mm) - reach_mm),
                static_cast<float>(std::min(pose.y_mm, to.y_mm) - reach_mm));
    glUniform2f(robot_shadow_max, static_cast<float>(std::max(pose.x_mm, to.x_mm) + reach_mm),
                static_cast<float>(std::max(pose.y_mm, to.y_mm) + reach_mm));
    glUniform2f(robot_shadow_from, static_cast<float>(pose.x_mm), static_cast<float>(pose.y_mm));
    glUniform2f(robot_shadow_to, static_cast<float>(to.x_mm), static_cast<float>(to.y_mm));
    glUniform1f(robot_shadow_penumbra, static_cast<float>(penumbra_mm));
    glBindVertexArray(square_vertex_array);
    glEnable(GL_BLEND);
    glDepthMask(GL_FALSE);
    glDrawArrays(GL_TRIANGLES, 0, 6);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glBindVertexArray(scene_vertex_array);
  }

  void updateLightField(const Lighting& lighting) {
    if (light_field_valid && sameFloorLight(light_field_lighting, lighting)) {
      return;
    }
    light_field = buildFloorLightField(map, lighting, realism);
    lamp = spotLamp(map, lighting, realism);
    glBindVertexArray(decal_vertex_array);
    // The array buffer binding is not the vertex array's: name it.
    glBindBuffer(GL_ARRAY_BUFFER, decal_vertex_buffer);
    glBufferData(
        GL_ARRAY_BUFFER,
        static_cast<GLsizeiptr>(light_field.vertices.size() * sizeof(FloorLightField::Vertex)),
        light_field.vertices.data(), GL_STATIC_DRAW);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(light_field.indices.size() * sizeof(std::uint32_t)),
                 light_field.indices.data(), GL_STATIC_DRAW);
    glBindVertexArray(scene_vertex_array);
    light_field_lighting = lighting;
    light_field_valid = true;
  }

  // The lamp's pool and the shadow patches, multiplied onto what lies flat on the floor; only the
  // tiles that reach the view are drawn.
  void drawLightField(const Lighting& lighting) {
    updateLightField(lighting);
    if (light_field.empty()) {
      return;
    }
    // The tiles that may meet the view, consecutive ones in the index buffer merged into one
    // range, drawn in one call: the same triangles in the same order as a call per tile.
    const double center_x = view_center_mm[0];
    const double center_y = view_center_mm[1];
    light_field_counts.clear();
    light_field_offsets.clear();
    std::uint32_t range_end = 0;
    for (const FloorLightField::Tile& tile : light_field.tiles) {
      const double dx = std::max({tile.min.x_mm - center_x, 0.0, center_x - tile.max.x_mm});
      const double dy = std::max({tile.min.y_mm - center_y, 0.0, center_y - tile.max.y_mm});
      if (std::hypot(dx, dy) > view_radius_mm ||
          !mayBeInView(
              (tile.min.x_mm + tile.max.x_mm) / 2.0, (tile.min.y_mm + tile.max.y_mm) / 2.0,
              std::hypot(tile.max.x_mm - tile.min.x_mm, tile.max.y_mm - tile.min.y_mm) / 2.0)) {
        continue;
      }
      if (!light_field_counts.empty() && tile.first_index == range_end) {
        light_field_counts.back() += static_cast<GLsizei>(tile.index_count);
      } else {
        light_field_counts.push_back(static_cast<GLsizei>(tile.index_count));
        light_field_offsets.push_back(
            reinterpret_cast<const void*>(tile.first_index * sizeof(std::uint32_t)));
      }
      range_end = tile.first_index + tile.index_count;
    }
    if (light_field_counts.empty()) {
      return;
    }
    glUseProgram(decal_program);
    glUniformMatrix4fv(decal_clip_from_world, 1, GL_FALSE, clip_from_world);
    glBindVertexArray(decal_vertex_array);
    glEnable(GL_BLEND);
    glDepthMask(GL_FALSE);
    glMultiDrawElements(GL_TRIANGLES, light_field_counts.data(), GL_UNSIGNED_INT,
                        light_field_offsets.data(),
                        static_cast<GLsizei>(light_field_counts.size()));
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glBindVertexArray(scene_vertex_array);
  }

  // Object ids, the floor cleared to its id.
  void drawIds() {
    glUseProgram(id_program);
    glUniformMatrix4fv(id_clip_from_world, 1, GL_FALSE, clip_from_world);
    glClearColor(static_cast<float>(ObjectId::kFloor) / 255.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    drawVisibleObjects();
  }

  // Reading back in the frame buffer's own layout (BGRA) and dropping alpha with OpenCV's SIMD
  // code is about twice as fast as letting Mesa convert to GL_BGR; bgrFromBgra drops it in half
  // of OpenCV's time (5 us against 11 us per 320x240 frame).
  void readBack(cv::Mat& image_bgr) {
    glReadPixels(0, 0, width_px, height_px, GL_BGRA, GL_UNSIGNED_BYTE, read_back_bgra.data);
    image_bgr.create(height_px, width_px, CV_8UC3);
    if (lens_map_x.empty()) {
      bgrFromBgra(read_back_bgra, image_bgr);
      return;
    }
    lens_remap->apply(read_back_bgra, image_bgr);
  }

  GroundTruth truthFromIds() {
    // The ids are in the red channel: byte 2 of each BGRA pixel, counted where they are read back
    // without a lens; through the lens, the pixel each image pixel shows.
    glReadPixels(0, 0, width_px, height_px, GL_BGRA, GL_UNSIGNED_BYTE, read_back_bgra.data);
    IdImage image{read_back_bgra.data + 2, 4, read_back_bgra.step, width_px, height_px};
    if (!lens_map_x.empty()) {
      cv::extractChannel(read_back_bgra, pinhole_ids, 2);
      cv::remap(pinhole_ids, ids, lens_map_x, lens_map_y, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
      image = {ids.data, 1, ids.step, width_px, height_px};
    }
    return truthFromIdImage(image, pixel_area_mm2, green_area_mm2);
  }
};

LabRenderer::LabRenderer(const world::LabMap& map, const robot::CameraModel& camera,
                         const SceneRealism& realism)
    : impl_((validate(realism), std::make_unique<Impl>(map, camera, realism))) {
  impl_->applyCamera(camera);
  impl_->createContext();
  impl_->createBuffers();
  impl_->uploadSceneMesh();
  impl_->buildPrograms();
  impl_->buildRealismPrograms();
  impl_->setUpState();
}

void LabRenderer::setCamera(const robot::CameraModel& camera) {
  if (sameCamera(camera.params(), impl_->camera.params())) return;
  impl_->makeCurrent();
  impl_->applyCamera(camera);
}

void LabRenderer::setScene(const SceneRealism& realism) {
  validate(realism);
  if (realism == impl_->realism) return;
  impl_->makeCurrent();
  impl_->realism = realism;
  impl_->uploadSceneMesh();
  impl_->buildRealismPrograms();
  glBindVertexArray(impl_->scene_vertex_array);
}

LabRenderer::~LabRenderer() = default;
LabRenderer::LabRenderer(LabRenderer&&) noexcept = default;
LabRenderer& LabRenderer::operator=(LabRenderer&&) noexcept = default;

RenderOutput LabRenderer::render(const robot::Pose2D& robot_pose, const Lighting& lighting,
                                 std::uint64_t frame_index, bool want_truth) {
  RenderOutput output;
  renderInto(robot_pose, lighting, frame_index, want_truth, output);
  return output;
}

void LabRenderer::renderInto(const robot::Pose2D& robot_pose, const Lighting& lighting,
                             std::uint64_t frame_index, bool want_truth, RenderOutput& output) {
  validate(lighting);
  if (!std::isfinite(robot_pose.x_mm) || !std::isfinite(robot_pose.y_mm) ||
      !std::isfinite(robot_pose.heading_deg)) {
    throw std::invalid_argument("render: the robot pose must be finite");
  }
  Impl& impl = *impl_;
  impl.makeCurrent();
  impl.updateClipFromWorld(robot_pose);
  impl.selectVisibleObjects();
  impl.drawScene(lighting);
  impl.drawLightField(lighting);
  if (impl.realism.robot_shadow_darkness > 0.0) {
    impl.drawRobotShadow(robot_pose, lighting);
  }
  if (impl.realism.floor_gloss > 0.0) {
    impl.updateLightField(lighting);
    impl.drawHighlight(lighting);
  }
  impl.readBack(output.image_bgr);
  if (want_truth) {
    impl.drawIds();
    output.truth = impl.truthFromIds();
  } else {
    output.truth.reset();
  }
  impl.lens_blur.apply(output.image_bgr, lighting.blur_sigma_px);
  if (lighting.noise_sigma > 0.0) {
    impl.sensor_noise.apply(output.image_bgr, lighting.noise_sigma, lighting.seed, frame_index);
  }
}

void LabRenderer::clearAndReadBack(cv::Mat& image_bgr) {
  impl_->makeCurrent();
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  impl_->readBack(image_bgr);
}

const robot::CameraModel& LabRenderer::camera() const { return impl_->camera; }
const world::LabMap& LabRenderer::map() const { return impl_->map; }
const SceneRealism& LabRenderer::sceneRealism() const { return impl_->realism; }

}  // namespace speedy::render

#include "render/show/show_renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "render/gl/framebuffer.h"
#include "render/gl/gl_objects.h"
#include "render/show/show_shaders.h"

namespace swan::render {
namespace {

// Night palette (linear RGB).
constexpr std::array<float, 3> kZenith = {0.004F, 0.007F, 0.022F};
constexpr std::array<float, 3> kHorizon = {0.05F, 0.06F, 0.105F};
constexpr std::array<float, 3> kGround = {0.028F, 0.03F, 0.034F};
constexpr std::array<float, 3> kPadFill = {0.1F, 0.105F, 0.115F};
constexpr std::array<float, 3> kPadRim = {0.3F, 0.31F, 0.34F};
constexpr std::array<float, 4> kVolumeRgba = {0.3F, 0.42F, 0.65F, 0.5F};
// The ground's haze distance as a multiple of the show's radius: the pads stay clear, the far
// ground melts into the horizon.
constexpr double kFogRadii = 4.0;
// Pads are drawn this fraction of their pitch wide; the pitch is estimated from the pads' box as
// if they formed a square grid.
constexpr double kPadSizeOfPitch = 0.55;
constexpr double kMinPadPitchM = 0.05;
constexpr double kDefaultPadPitchM = 1.0;
// The default volume box extends the show's bounds by this fraction of their size on each side
// (at least one drone radius), so drones on the boundary are not drawn on the lines.
constexpr double kVolumeMarginFraction = 0.02;

// Per-vertex layout of the drone buffer (one point per drone).
struct DroneVertex {
  std::array<float, 4> position_glow;
  std::array<float, 4> colour;
};

struct LineVertex {
  std::array<float, 3> position;
  std::array<float, 4> rgba;
};

void SetVec3(const GladGLContext& gl, GLint location, const Eigen::Vector3f& v) {
  gl.Uniform3f(location, v.x(), v.y(), v.z());
}

void SetVec3(const GladGLContext& gl, GLint location, const std::array<float, 3>& v) {
  gl.Uniform3f(location, v[0], v[1], v[2]);
}

// glVertexAttribPointer takes the offset into the bound buffer as a pointer.
const void* BufferOffset(std::size_t bytes) {
  return reinterpret_cast<const void*>(bytes);  // NOLINT(performance-no-int-to-ptr)
}

std::vector<LineVertex> BoxLines(const Bounds& box) {
  const auto corners = box.Corners();
  std::vector<LineVertex> lines;
  // Corners i and j share an edge when they differ in exactly one bit.
  for (int i = 0; i < 8; ++i) {
    for (int bit = 0; bit < 3; ++bit) {
      const int j = i | (1 << bit);
      if (j == i) continue;
      for (int end : {i, j}) {
        const Eigen::Vector3f p = corners[end].cast<float>();
        lines.push_back({{p.x(), p.y(), p.z()},
                         {kVolumeRgba[0], kVolumeRgba[1], kVolumeRgba[2], kVolumeRgba[3]}});
      }
    }
  }
  return lines;
}

}  // namespace

struct ShowRenderer::Impl {
  const GlContext* context = nullptr;
  const Show* show = nullptr;
  Bounds box = Bounds::Around(Eigen::Vector3d::Zero());
  double pad_half_size_m = 0.0;
  int pad_count = 0;

  ShaderProgram sky;
  ShaderProgram pads;
  ShaderProgram lines;
  ShaderProgram drones;
  GlObject empty_vao;
  GlObject pad_vao;
  GlObject pad_buffer;
  GlObject line_vao;
  GlObject line_buffer;
  GlObject drone_vao;
  GlObject drone_buffer;
  std::optional<Framebuffer> target;

  // Scratch, kept to avoid reallocating each frame.
  std::vector<DroneVertex> drone_vertices;
  std::vector<LineVertex> line_vertices;

  const GladGLContext& Gl() const { return context->Gl(); }

  Expected<void> Build() {
    const GladGLContext& gl = Gl();
    auto sky_program =
        ShaderProgram::Build(gl, "show sky", internal::kSkyVertex, internal::kSkyFragment);
    if (!sky_program) return tl::unexpected(sky_program.error());
    auto pad_program =
        ShaderProgram::Build(gl, "show pads", internal::kPadVertex, internal::kPadFragment);
    if (!pad_program) return tl::unexpected(pad_program.error());
    auto line_program =
        ShaderProgram::Build(gl, "show lines", internal::kLineVertex, internal::kLineFragment);
    if (!line_program) return tl::unexpected(line_program.error());
    auto drone_program =
        ShaderProgram::Build(gl, "show drones", internal::kDroneVertex, internal::kDroneFragment);
    if (!drone_program) return tl::unexpected(drone_program.error());
    sky = std::move(*sky_program);
    pads = std::move(*pad_program);
    lines = std::move(*line_program);
    drones = std::move(*drone_program);

    empty_vao = GlObject(gl, GlObjectKind::kVertexArray);
    pad_vao = GlObject(gl, GlObjectKind::kVertexArray);
    pad_buffer = GlObject(gl, GlObjectKind::kBuffer);
    gl.BindVertexArray(pad_vao.Id());
    gl.BindBuffer(GL_ARRAY_BUFFER, pad_buffer.Id());
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);

    line_vao = GlObject(gl, GlObjectKind::kVertexArray);
    line_buffer = GlObject(gl, GlObjectKind::kBuffer);
    gl.BindVertexArray(line_vao.Id());
    gl.BindBuffer(GL_ARRAY_BUFFER, line_buffer.Id());
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex),
                           BufferOffset(offsetof(LineVertex, position)));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(LineVertex),
                           BufferOffset(offsetof(LineVertex, rgba)));

    drone_vao = GlObject(gl, GlObjectKind::kVertexArray);
    drone_buffer = GlObject(gl, GlObjectKind::kBuffer);
    gl.BindVertexArray(drone_vao.Id());
    gl.BindBuffer(GL_ARRAY_BUFFER, drone_buffer.Id());
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(DroneVertex),
                           BufferOffset(offsetof(DroneVertex, position_glow)));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(DroneVertex),
                           BufferOffset(offsetof(DroneVertex, colour)));

    gl.BindVertexArray(0);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    return CheckGlError(gl, "setting up the show renderer");
  }

  // Two triangles per pad, pad_half_size_m across each way from its centre.
  void UploadPads() {
    const GladGLContext& gl = Gl();
    pad_count = show == nullptr ? 0 : static_cast<int>(show->drones.size());
    Bounds pad_box = Bounds::Around(Eigen::Vector3d::Zero());
    if (pad_count > 0) pad_box = Bounds::Around(show->drones.front().pad_m);
    for (int k = 0; k < pad_count; ++k) pad_box.Extend(show->drones[k].pad_m);
    const Eigen::Vector3d size = pad_box.Size();
    const double area = size.x() * size.y();
    double pitch = kDefaultPadPitchM;
    if (pad_count > 1 && area > 0.0) {
      pitch = std::max(std::sqrt(area / pad_count), kMinPadPitchM);
    } else if (pad_count > 1 && size.maxCoeff() > 0.0) {
      pitch = std::max(size.maxCoeff() / (pad_count - 1), kMinPadPitchM);
    }
    pad_half_size_m = 0.5 * kPadSizeOfPitch * pitch;

    constexpr std::array<std::array<float, 2>, 6> kCorners = {
        {{-1.0F, -1.0F}, {1.0F, -1.0F}, {1.0F, 1.0F}, {-1.0F, -1.0F}, {1.0F, 1.0F}, {-1.0F, 1.0F}}};
    std::vector<float> vertices;
    vertices.reserve(static_cast<std::size_t>(pad_count) * kCorners.size() * 4);
    const auto half = static_cast<float>(pad_half_size_m);
    for (int k = 0; k < pad_count; ++k) {
      const Eigen::Vector3d& pad = show->drones[k].pad_m;
      for (const auto& corner : kCorners) {
        vertices.push_back(static_cast<float>(pad.x()) + corner[0] * half);
        vertices.push_back(static_cast<float>(pad.y()) + corner[1] * half);
        vertices.push_back(corner[0]);
        vertices.push_back(corner[1]);
      }
    }
    gl.BindBuffer(GL_ARRAY_BUFFER, pad_buffer.Id());
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                  vertices.empty() ? nullptr : vertices.data(), GL_STATIC_DRAW);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
  }

  Expected<void> Draw(double t, const Camera& camera, int width, int height,
                      const ShowRenderOptions& options) {
    if (width < 1 || height < 1) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "cannot draw a " + std::to_string(width) + "x" + std::to_string(height) +
                           " image; both sides must be at least 1 pixel");
    }
    if (auto ok = options.Validate(); !ok) return ok;
    const GladGLContext& gl = Gl();
    const double aspect = static_cast<double>(width) / height;
    const Eigen::Matrix4f view_proj = camera.ProjectionMatrix(aspect) * camera.ViewMatrix();

    gl.Viewport(0, 0, width, height);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_CULL_FACE);
    gl.Disable(GL_SCISSOR_TEST);
    gl.Disable(GL_BLEND);
    DrawSky(camera, aspect, options);

    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    if (options.show_pads && options.show_ground && pad_count > 0) DrawPads(view_proj);
    if (options.show_volume) {
      Bounds volume = options.volume.value_or(DefaultVolume(options));
      line_vertices = BoxLines(volume);
      DrawLines(view_proj);
    }
    if (show != nullptr && options.trail_s > 0.0) {
      const std::vector<TrailPoint> trail = TrailSegmentsAt(*show, t, options);
      line_vertices.clear();
      line_vertices.reserve(trail.size());
      for (const TrailPoint& p : trail) {
        line_vertices.push_back({{p.position.x(), p.position.y(), p.position.z()},
                                 {p.rgba[0], p.rgba[1], p.rgba[2], p.rgba[3]}});
      }
      gl.BlendFunc(GL_SRC_ALPHA, GL_ONE);
      DrawLines(view_proj);
    }
    if (show != nullptr) {
      gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      DrawDrones(t, camera, view_proj, width, height, aspect, options);
    }

    gl.Disable(GL_BLEND);
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    return CheckGlError(gl, "drawing the show");
  }

  Bounds DefaultVolume(const ShowRenderOptions& options) const {
    Bounds volume = box;
    const double margin =
        std::max(kVolumeMarginFraction * box.Size().maxCoeff(), options.drone_radius_m);
    volume.min -= Eigen::Vector3d::Constant(margin);
    volume.max += Eigen::Vector3d::Constant(margin);
    volume.min.z() = std::max(volume.min.z(), std::min(box.min.z(), 0.0));
    return volume;
  }

  void DrawSky(const Camera& camera, double aspect, const ShowRenderOptions& options) {
    const GladGLContext& gl = Gl();
    const Eigen::Vector3d forward = (camera.target - camera.eye).normalized();
    const Eigen::Vector3d right = forward.cross(camera.up).normalized();
    const Eigen::Vector3d up = right.cross(forward);
    const double tan_half = std::tan(0.5 * camera.vertical_fov_deg * std::numbers::pi / 180.0);
    const double fog_m = kFogRadii * std::max(box.Radius(), 1.0);
    sky.Use();
    SetVec3(gl, sky.Uniform("u_eye"), camera.eye.cast<float>());
    SetVec3(gl, sky.Uniform("u_forward"), forward.cast<float>());
    SetVec3(gl, sky.Uniform("u_right"), right.cast<float>());
    SetVec3(gl, sky.Uniform("u_up"), up.cast<float>());
    gl.Uniform2f(sky.Uniform("u_half_extent"), static_cast<float>(tan_half * aspect),
                 static_cast<float>(tan_half));
    SetVec3(gl, sky.Uniform("u_zenith"), kZenith);
    SetVec3(gl, sky.Uniform("u_horizon"), kHorizon);
    SetVec3(gl, sky.Uniform("u_ground"), kGround);
    gl.Uniform1f(sky.Uniform("u_fog_m"), static_cast<float>(fog_m));
    gl.Uniform1i(sky.Uniform("u_show_ground"), options.show_ground ? 1 : 0);
    gl.BindVertexArray(empty_vao.Id());
    gl.DrawArrays(GL_TRIANGLES, 0, 6 * internal::kSkyGridColumns * internal::kSkyGridRows);
  }

  void DrawPads(const Eigen::Matrix4f& view_proj) {
    const GladGLContext& gl = Gl();
    pads.Use();
    gl.UniformMatrix4fv(pads.Uniform("u_view_proj"), 1, GL_FALSE, view_proj.data());
    SetVec3(gl, pads.Uniform("u_fill"), kPadFill);
    SetVec3(gl, pads.Uniform("u_rim"), kPadRim);
    gl.BindVertexArray(pad_vao.Id());
    gl.DrawArrays(GL_TRIANGLES, 0, 6 * pad_count);
  }

  // Draws line_vertices as GL_LINES.
  void DrawLines(const Eigen::Matrix4f& view_proj) {
    if (line_vertices.empty()) return;
    const GladGLContext& gl = Gl();
    lines.Use();
    gl.UniformMatrix4fv(lines.Uniform("u_view_proj"), 1, GL_FALSE, view_proj.data());
    gl.BindVertexArray(line_vao.Id());
    gl.BindBuffer(GL_ARRAY_BUFFER, line_buffer.Id());
    gl.BufferData(GL_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(line_vertices.size() * sizeof(LineVertex)),
                  line_vertices.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_LINES, 0, static_cast<GLsizei>(line_vertices.size()));
  }

  void DrawDrones(double t, const Camera& camera, const Eigen::Matrix4f& view_proj, int width,
                  int height, double aspect, const ShowRenderOptions& options) {
    const std::vector<DroneInstance> instances = DroneInstancesAt(*show, t, options);
    if (instances.empty()) return;
    drone_vertices.resize(instances.size());
    for (std::size_t i = 0; i < instances.size(); ++i) {
      const DroneInstance& d = instances[i];
      drone_vertices[i] = {{d.position.x(), d.position.y(), d.position.z(), d.glows ? 1.0F : 0.0F},
                           {d.colour.x(), d.colour.y(), d.colour.z(), 0.0F}};
    }
    const GladGLContext& gl = Gl();
    drones.Use();
    gl.UniformMatrix4fv(drones.Uniform("u_view_proj"), 1, GL_FALSE, view_proj.data());
    gl.Uniform2f(drones.Uniform("u_viewport_px"), static_cast<float>(width),
                 static_cast<float>(height));
    gl.Uniform1f(drones.Uniform("u_focal"), camera.ProjectionMatrix(aspect)(1, 1));
    gl.Uniform1f(drones.Uniform("u_radius_m"), static_cast<float>(options.drone_radius_m));
    gl.Uniform1f(drones.Uniform("u_min_radius_px"),
                 static_cast<float>(options.min_drone_radius_px));
    gl.Uniform1f(drones.Uniform("u_glow_factor"), static_cast<float>(options.glow_radius_factor));
    gl.Uniform1f(drones.Uniform("u_glow_strength"), static_cast<float>(options.glow_strength));
    GLfloat range[2] = {1.0F, 64.0F};
    gl.GetFloatv(GL_POINT_SIZE_RANGE, range);
    gl.Uniform1f(drones.Uniform("u_max_point_px"), range[1]);
    gl.Enable(GL_PROGRAM_POINT_SIZE);
    gl.BindVertexArray(drone_vao.Id());
    gl.BindBuffer(GL_ARRAY_BUFFER, drone_buffer.Id());
    gl.BufferData(GL_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(drone_vertices.size() * sizeof(DroneVertex)),
                  drone_vertices.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(drone_vertices.size()));
    gl.Disable(GL_PROGRAM_POINT_SIZE);
  }

  Expected<void> DrawToTarget(double t, const Camera& camera, int width, int height,
                              const ShowRenderOptions& options) {
    if (width < 1 || height < 1) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "cannot render a " + std::to_string(width) + "x" + std::to_string(height) +
                           " image; both sides must be at least 1 pixel");
    }
    if (!target || target->Width() != width || target->Height() != height) {
      target.reset();
      auto created = Framebuffer::Create(*context, width, height);
      if (!created) return tl::unexpected(created.error());
      target = std::move(*created);
    }
    const GladGLContext& gl = Gl();
    GLint previous = 0;
    gl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous);
    target->Bind();
    auto drawn = Draw(t, camera, width, height, options);
    gl.BindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
    return drawn;
  }
};

ShowRenderer::ShowRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ShowRenderer::~ShowRenderer() = default;

Expected<std::unique_ptr<ShowRenderer>> ShowRenderer::Create(const GlContext& context) {
  auto impl = std::make_unique<Impl>();
  impl->context = &context;
  if (auto built = impl->Build(); !built) return tl::unexpected(built.error());
  impl->UploadPads();
  return std::unique_ptr<ShowRenderer>(new ShowRenderer(std::move(impl)));
}

void ShowRenderer::SetShow(const Show& show) {
  impl_->show = &show;
  impl_->box = ShowBounds(show);
  impl_->UploadPads();
}

const Bounds& ShowRenderer::ShowBox() const { return impl_->box; }

Expected<void> ShowRenderer::Draw(double t, const Camera& camera, int width, int height,
                                  const ShowRenderOptions& options) {
  return impl_->Draw(t, camera, width, height, options);
}

Expected<cv::Mat> ShowRenderer::Render(double t, const Camera& camera, int width, int height,
                                       const ShowRenderOptions& options) {
  if (auto drawn = impl_->DrawToTarget(t, camera, width, height, options); !drawn) {
    return tl::unexpected(drawn.error());
  }
  return impl_->target->ReadColour();
}

Expected<void> ShowRenderer::RenderWithoutReadback(double t, const Camera& camera, int width,
                                                   int height, const ShowRenderOptions& options) {
  if (auto drawn = impl_->DrawToTarget(t, camera, width, height, options); !drawn) return drawn;
  impl_->Gl().Finish();
  return {};
}

}  // namespace swan::render

#include "render/studio/studio_renderer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "render/gl/framebuffer.h"
#include "render/gl/gl_objects.h"

namespace swan::render {
namespace {

// Vertex attributes interleaved: position (3), normal (3), surface coordinates (2).
constexpr int kFloatsPerVertex = 8;
// Frames posed ahead of the one being drawn (in parallel on the CPU).
constexpr int kPoseBatch = 8;

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_view_projection;
out vec3 v_normal;
out vec2 v_uv;
void main() {
  v_normal = a_normal;
  v_uv = a_uv;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
)";

// StudioLighting's formula; albedo textures are sRGB, light adds up in linear RGB.
constexpr const char* kColourShader = R"(#version 330 core
in vec3 v_normal;
in vec2 v_uv;
uniform sampler2D u_albedo;
uniform int u_lit;
uniform vec3 u_key_direction;
uniform vec3 u_key_rgb;
uniform float u_key_wrap;
uniform vec3 u_sky_rgb;
uniform vec3 u_ground_rgb;
uniform int u_decal;
uniform float u_opacity;
layout(location = 0) out vec4 o_colour;
void main() {
  vec3 albedo = texture(u_albedo, v_uv).rgb;
  if (u_decal != 0) {
    float fade = 1.0 - smoothstep(0.25, 1.0, length(2.0 * v_uv - 1.0));
    o_colour = vec4(albedo, u_opacity * fade);
    return;
  }
  if (u_lit == 0) {
    o_colour = vec4(albedo, 1.0);
    return;
  }
  vec3 n = normalize(v_normal);
  float key = max(0.0, (dot(n, u_key_direction) + u_key_wrap) / (1.0 + u_key_wrap));
  vec3 light = u_key_rgb * key + mix(u_ground_rgb, u_sky_rgb, 0.5 * (n.z + 1.0));
  // sRGB approximated by a gamma of 2 (square in, square root out): cheap on llvmpipe.
  vec3 linear = albedo * albedo * light;
  o_colour = vec4(sqrt(clamp(linear, 0.0, 1.0)), 1.0);
}
)";

// Ground truth of the frontmost surface: the part id in the red channel of the 8-bit colour
// attachment (exact: an integer over 255), and the surface coordinates packed into one 32-bit
// integer, u in bits 16..30 (15 bits) and v in bits 0..15, both zero for the set. Integer and 8-bit
// targets read back far faster than float ones on llvmpipe.
constexpr int kUBits = 15;
constexpr const char* kTruthShader = R"(#version 330 core
in vec3 v_normal;
in vec2 v_uv;
uniform int u_part;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out uint o_surface;
void main() {
  o_colour = vec4(float(u_part) / 255.0, 0.0, 0.0, 1.0);
  if (u_part > 0) {
    uint u = uint(round(clamp(v_uv.x, 0.0, 1.0) * 32767.0));
    uint v = uint(round(clamp(v_uv.y, 0.0, 1.0) * 65535.0));
    o_surface = (u << 16) | v;
  } else {
    o_surface = 0u;
  }
}
)";
// The largest part id the ground-truth pass can write.
constexpr int kMaxPartId = 255;

void SetVec3(const GladGLContext& gl, GLint location, const Eigen::Vector3f& v) {
  gl.Uniform3f(location, v.x(), v.y(), v.z());
}

// A mesh uploaded to GL: its own vertex array, or a range of a shared one.
struct DrawItem {
  GLint first_index = 0;  // byte offset / 4 into the index buffer
  GLsizei index_count = 0;
  GLint base_vertex = 0;
  int part_id = 0;
  int texture = -1;
  bool lit = true;
  bool decal = false;
  float opacity = 1.0F;
};

// Appends `mesh` to interleaved vertex and index arrays.
DrawItem Append(const studio::SurfaceMesh& mesh, std::vector<float>& vertices,
                std::vector<std::uint32_t>& indices) {
  DrawItem item;
  item.base_vertex = static_cast<GLint>(vertices.size() / kFloatsPerVertex);
  item.first_index = static_cast<GLint>(indices.size());
  item.index_count = static_cast<GLsizei>(mesh.indices.size());
  item.part_id = mesh.part_id;
  item.texture = mesh.texture;
  item.lit = mesh.lit;
  item.decal = mesh.decal;
  item.opacity = mesh.opacity;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto& p = mesh.positions[i];
    const auto& n = mesh.normals[i];
    const auto& t = mesh.uv[i];
    vertices.insert(vertices.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), t.x(), t.y()});
  }
  indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
  return item;
}

}  // namespace

Camera ToRenderCamera(const studio::StudioCamera& camera) {
  Camera out;
  out.eye = camera.eye;
  out.target = camera.target;
  out.up = camera.up;
  out.vertical_fov_deg = camera.vertical_fov_deg;
  out.near_m = camera.near_m;
  out.far_m = camera.far_m;
  return out;
}

struct StudioRenderer::Impl {
  const GlContext* context = nullptr;
  studio::StudioScene scene;
  ShaderProgram colour_program;
  ShaderProgram truth_program;
  std::vector<GlObject> textures;
  GlObject white_texture;
  // The set: uploaded once.
  GlObject set_vao;
  GlObject set_vertices;
  GlObject set_indices;
  std::vector<DrawItem> set_items_front_to_back;
  // The subject: re-uploaded every frame.
  GlObject subject_vao;
  GlObject subject_vertices;
  GlObject subject_indices;
  std::vector<DrawItem> subject_items;
  std::vector<DrawItem> effect_items;
  std::vector<float> vertex_scratch;
  std::vector<std::uint32_t> index_scratch;
  std::pair<std::size_t, std::size_t> subject_capacity{0, 0};
  cv::Mat colour_readback;
  cv::Mat colour_small;
  cv::Mat part_readback;
  cv::Mat coordinate_readback;
  std::optional<Framebuffer> colour_target;
  std::optional<Framebuffer> truth_target;
  int supersample = 1;

  explicit Impl(const studio::StudioScene& s) : scene(s) {}

  const GladGLContext& Gl() const { return context->Gl(); }

  void SetUpVertexArray(const GlObject& vao, const GlObject& vertices, const GlObject& indices) {
    const auto& gl = Gl();
    gl.BindVertexArray(vao.Id());
    gl.BindBuffer(GL_ARRAY_BUFFER, vertices.Id());
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, indices.Id());
    const GLsizei stride = kFloatsPerVertex * sizeof(float);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(3 * sizeof(float)));
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(6 * sizeof(float)));
    gl.BindVertexArray(0);
  }

  // Uploads the scratch arrays. `capacity` (bytes of each buffer, updated) lets the per-frame
  // buffers keep their storage and take the new data with BufferSubData.
  void Upload(const GlObject& vertices, const GlObject& indices, GLenum usage,
              std::pair<std::size_t, std::size_t>& capacity) {
    const auto& gl = Gl();
    auto put = [&](GLenum target, GLuint buffer, const void* data, std::size_t bytes,
                   std::size_t& reserved) {
      gl.BindBuffer(target, buffer);
      if (bytes > reserved) {
        reserved = bytes + bytes / 2;
        gl.BufferData(target, static_cast<GLsizeiptr>(reserved), nullptr, usage);
      }
      gl.BufferSubData(target, 0, static_cast<GLsizeiptr>(bytes), data);
      gl.BindBuffer(target, 0);
    };
    put(GL_ARRAY_BUFFER, vertices.Id(), vertex_scratch.data(),
        vertex_scratch.size() * sizeof(float), capacity.first);
    put(GL_ELEMENT_ARRAY_BUFFER, indices.Id(), index_scratch.data(),
        index_scratch.size() * sizeof(std::uint32_t), capacity.second);
  }

  // glReadPixels of one attachment of `target` into `into` (reallocated only when the size or
  // type changes), rows bottom-up as GL stores them.
  void ReadPixels(const Framebuffer& target, GLenum attachment, GLenum format, GLenum type,
                  cv::Mat& into, int mat_type) {
    const auto& gl = Gl();
    into.create(target.Height(), target.Width(), mat_type);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, target.Handle());
    gl.ReadBuffer(attachment);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.PixelStorei(GL_PACK_ROW_LENGTH, 0);
    gl.ReadPixels(0, 0, target.Width(), target.Height(), format, type, into.data);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  }

  GLuint UploadTexture(const cv::Mat& bgr) {
    const auto& gl = Gl();
    GlObject texture(gl, GlObjectKind::kTexture);
    gl.BindTexture(GL_TEXTURE_2D, texture.Id());
    cv::Mat continuous = bgr.isContinuous() ? bgr : bgr.clone();
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, continuous.cols, continuous.rows, 0, GL_BGR,
                  GL_UNSIGNED_BYTE, continuous.data);
    gl.GenerateMipmap(GL_TEXTURE_2D);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    gl.BindTexture(GL_TEXTURE_2D, 0);
    const GLuint id = texture.Id();
    textures.push_back(std::move(texture));
    return id;
  }

  Expected<void> Init(const GlContext& gl_context) {
    context = &gl_context;
    const auto& gl = Gl();
    auto colour = ShaderProgram::Build(gl, "studio colour", kVertexShader, kColourShader);
    if (!colour) return tl::unexpected(colour.error());
    colour_program = std::move(*colour);
    auto truth = ShaderProgram::Build(gl, "studio ground truth", kVertexShader, kTruthShader);
    if (!truth) return tl::unexpected(truth.error());
    truth_program = std::move(*truth);

    for (const auto& texture : scene.Textures()) UploadTexture(texture.bgr);
    UploadTexture(cv::Mat(1, 1, CV_8UC3, cv::Scalar(255, 255, 255)));
    white_texture = std::move(textures.back());
    textures.pop_back();

    vertex_scratch.clear();
    index_scratch.clear();
    // The set lists the sky first and props last: drawn in reverse, nearer things come first.
    for (const auto& mesh : scene.SetMeshes()) {
      set_items_front_to_back.push_back(Append(mesh, vertex_scratch, index_scratch));
    }
    std::reverse(set_items_front_to_back.begin(), set_items_front_to_back.end());
    set_vao = GlObject(gl, GlObjectKind::kVertexArray);
    set_vertices = GlObject(gl, GlObjectKind::kBuffer);
    set_indices = GlObject(gl, GlObjectKind::kBuffer);
    std::pair<std::size_t, std::size_t> set_capacity{0, 0};
    Upload(set_vertices, set_indices, GL_STATIC_DRAW, set_capacity);
    SetUpVertexArray(set_vao, set_vertices, set_indices);
    subject_vao = GlObject(gl, GlObjectKind::kVertexArray);
    subject_vertices = GlObject(gl, GlObjectKind::kBuffer);
    subject_indices = GlObject(gl, GlObjectKind::kBuffer);
    SetUpVertexArray(subject_vao, subject_vertices, subject_indices);

    supersample = std::clamp(scene.Params().supersample, 1, 4);
    auto colour_fb =
        Framebuffer::Create(gl_context, scene.Width() * supersample, scene.Height() * supersample);
    if (!colour_fb) return tl::unexpected(colour_fb.error());
    colour_target.emplace(std::move(*colour_fb));
    auto truth_fb =
        Framebuffer::Create(gl_context, scene.Width(), scene.Height(), {AttachmentFormat::kR32Ui});
    if (!truth_fb) return tl::unexpected(truth_fb.error());
    truth_target.emplace(std::move(*truth_fb));
    return CheckGlError(gl, "setting up the studio renderer");
  }

  void Draw(const GlObject& vao, const std::vector<DrawItem>& items, const ShaderProgram& program,
            bool colour) {
    const auto& gl = Gl();
    gl.BindVertexArray(vao.Id());
    const GLint part = program.Uniform("u_part");
    const GLint lit = program.Uniform("u_lit");
    const GLint decal = program.Uniform("u_decal");
    const GLint opacity = program.Uniform("u_opacity");
    for (const auto& item : items) {
      if (item.index_count == 0 || (item.decal && !colour)) continue;
      if (colour) {
        const GLuint texture = item.texture >= 0 && item.texture < static_cast<int>(textures.size())
                                   ? textures[static_cast<std::size_t>(item.texture)].Id()
                                   : white_texture.Id();
        gl.BindTexture(GL_TEXTURE_2D, texture);
        gl.Uniform1i(lit, item.lit ? 1 : 0);
        gl.Uniform1i(decal, item.decal ? 1 : 0);
        gl.Uniform1f(opacity, item.opacity);
      } else {
        gl.Uniform1i(part, item.part_id);
      }
      gl.DrawElementsBaseVertex(
          GL_TRIANGLES, item.index_count, GL_UNSIGNED_INT,
          reinterpret_cast<const void*>(static_cast<std::size_t>(item.first_index) *
                                        sizeof(std::uint32_t)),
          item.base_vertex);
    }
    gl.BindVertexArray(0);
  }

  Expected<StudioFrameImages> Render(const studio::PosedFrame& frame, bool surface_map) {
    const auto& gl = Gl();
    vertex_scratch.clear();
    index_scratch.clear();
    subject_items.clear();
    effect_items.clear();
    for (const auto& mesh : frame.subject) {
      subject_items.push_back(Append(mesh, vertex_scratch, index_scratch));
    }
    for (const auto& mesh : frame.effects) {
      effect_items.push_back(Append(mesh, vertex_scratch, index_scratch));
    }
    Upload(subject_vertices, subject_indices, GL_STREAM_DRAW, subject_capacity);

    const Camera camera = ToRenderCamera(frame.camera);
    const double aspect = static_cast<double>(scene.Width()) / scene.Height();
    const Eigen::Matrix4f view_projection = camera.ProjectionMatrix(aspect) * camera.ViewMatrix();
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.Disable(GL_CULL_FACE);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_SCISSOR_TEST);

    const Eigen::Vector3f clear = scene.ClearColor();
    colour_target->Clear(clear.x(), clear.y(), clear.z(), 1.0F);
    colour_program.Use();
    gl.UniformMatrix4fv(colour_program.Uniform("u_view_projection"), 1, GL_FALSE,
                        view_projection.data());
    const auto& light = scene.Lighting();
    SetVec3(gl, colour_program.Uniform("u_key_direction"), light.key_direction.normalized());
    SetVec3(gl, colour_program.Uniform("u_key_rgb"), light.key_rgb);
    gl.Uniform1f(colour_program.Uniform("u_key_wrap"), light.key_wrap);
    SetVec3(gl, colour_program.Uniform("u_sky_rgb"), light.sky_rgb);
    SetVec3(gl, colour_program.Uniform("u_ground_rgb"), light.ground_rgb);
    gl.Uniform1i(colour_program.Uniform("u_albedo"), 0);
    gl.ActiveTexture(GL_TEXTURE0);
    // Front to back (subject, props, ground, sky), so the depth test rejects hidden fragments
    // before they are shaded.
    Draw(subject_vao, subject_items, colour_program, true);
    Draw(set_vao, set_items_front_to_back, colour_program, true);
    // Decals: blended over the opaque picture, depth-tested but not written.
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.DepthMask(GL_FALSE);
    gl.DepthFunc(GL_LEQUAL);
    Draw(subject_vao, effect_items, colour_program, true);
    gl.DepthMask(GL_TRUE);
    gl.DepthFunc(GL_LESS);
    gl.Disable(GL_BLEND);
    gl.Uniform1i(colour_program.Uniform("u_decal"), 0);
    gl.BindTexture(GL_TEXTURE_2D, 0);

    truth_target->Clear(0.0F, 0.0F, 0.0F, 0.0F);
    truth_program.Use();
    gl.UniformMatrix4fv(truth_program.Uniform("u_view_projection"), 1, GL_FALSE,
                        view_projection.data());
    Draw(subject_vao, subject_items, truth_program, false);
    Draw(set_vao, set_items_front_to_back, truth_program, false);
    gl.UseProgram(0);
    gl.Disable(GL_DEPTH_TEST);
    if (auto ok = CheckGlError(gl, "drawing a studio frame"); !ok)
      return tl::unexpected(ok.error());

    StudioFrameImages images;
    const int width = scene.Width();
    const int height = scene.Height();
    // Read back into buffers kept between frames: touching fresh memory is what costs most on
    // a small virtual machine (a page fault per 4 KiB), far more than the copies themselves.
    ReadPixels(*colour_target, GL_COLOR_ATTACHMENT0, GL_BGRA, GL_UNSIGNED_BYTE, colour_readback,
               CV_8UC4);
    const cv::Mat* small = &colour_readback;
    if (supersample > 1) {
      cv::resize(colour_readback, colour_small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
      small = &colour_small;
    }
    ReadPixels(*truth_target, GL_COLOR_ATTACHMENT0, GL_RED, GL_UNSIGNED_BYTE, part_readback,
               CV_8UC1);
    if (surface_map) {
      ReadPixels(*truth_target, GL_COLOR_ATTACHMENT1, GL_RED_INTEGER, GL_UNSIGNED_INT,
                 coordinate_readback, CV_32SC1);
    }
    if (auto ok = CheckGlError(gl, "reading back a studio frame"); !ok) {
      return tl::unexpected(ok.error());
    }
    images.bgr = cv::Mat(height, width, CV_8UC3);
    images.mask = cv::Mat(height, width, CV_8UC1);
    if (surface_map) images.surface = cv::Mat(height, width, CV_16UC3);
    constexpr float kUScale = static_cast<float>((1 << kUBits) - 1);
    // GL rows run bottom-up; the images are top-down.
    tbb::parallel_for(0, height, [&](int row) {
      const int source = height - 1 - row;
      const auto* bgra = small->ptr<cv::Vec4b>(source);
      auto* bgr = images.bgr.ptr<cv::Vec3b>(row);
      for (int col = 0; col < width; ++col) bgr[col] = {bgra[col][0], bgra[col][1], bgra[col][2]};
      const auto* part_row = part_readback.ptr<unsigned char>(source);
      auto* mask = images.mask.ptr<unsigned char>(row);
      for (int col = 0; col < width; ++col) mask[col] = part_row[col] > 0 ? 255 : 0;
      if (!surface_map) return;
      const auto* packed = coordinate_readback.ptr<std::int32_t>(source);
      auto* surface = images.surface.ptr<cv::Vec3w>(row);
      for (int col = 0; col < width; ++col) {
        const auto bits = static_cast<std::uint32_t>(packed[col]);
        surface[col] =
            studio::EncodeSurfacePixel({part_row[col], static_cast<float>(bits >> 16) / kUScale,
                                        static_cast<float>(bits & 0xFFFFU) / 65535.0F});
      }
    });
    return images;
  }
};

StudioRenderer::StudioRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StudioRenderer::~StudioRenderer() = default;

Expected<std::unique_ptr<StudioRenderer>> StudioRenderer::Create(const GlContext& context,
                                                                 const studio::StudioScene& scene) {
  if (static_cast<int>(scene.Parts().size()) > kMaxPartId) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the studio renderer draws at most " + std::to_string(kMaxPartId) +
                         " subject parts, the scene has " + std::to_string(scene.Parts().size()));
  }
  auto impl = std::make_unique<Impl>(scene);
  if (auto ok = impl->Init(context); !ok) return tl::unexpected(ok.error());
  return std::unique_ptr<StudioRenderer>(new StudioRenderer(std::move(impl)));
}

Expected<StudioFrameImages> StudioRenderer::Render(const studio::PosedFrame& frame,
                                                   bool surface_map) {
  return impl_->Render(frame, surface_map);
}

Expected<studio::StudioClip> RenderStudioClip(const GlContext& context,
                                              const studio::StudioScene& scene,
                                              const Progress& progress) {
  auto renderer = StudioRenderer::Create(context, scene);
  if (!renderer) return tl::unexpected(renderer.error());
  const int frames = scene.FrameCount();
  const bool surface_maps = scene.Params().surface_maps;
  studio::StudioClip clip;
  clip.video = Video(scene.Width(), scene.Height(), scene.Fps());
  clip.video.Reserve(frames);
  auto& truth = clip.truth;
  truth.width = scene.Width();
  truth.height = scene.Height();
  truth.fps = scene.Fps();
  truth.masks = MaskSequence(scene.Width(), scene.Height());
  truth.masks.Reserve(frames);
  truth.parts = scene.Parts();
  for (int i = 0; i < frames; ++i) truth.cameras.push_back(scene.Camera(i));

  std::vector<studio::PosedFrame> batch;
  for (int start = 0; start < frames; start += kPoseBatch) {
    const int count = std::min(kPoseBatch, frames - start);
    batch.assign(static_cast<std::size_t>(count), {});
    tbb::parallel_for(0, count,
                      [&](int k) { batch[static_cast<std::size_t>(k)] = scene.Frame(start + k); });
    for (int k = 0; k < count; ++k) {
      if (progress.IsCancelled()) {
        return MakeError(ErrorCode::kCancelled, "rendering the studio clip was cancelled");
      }
      auto images = (*renderer)->Render(batch[static_cast<std::size_t>(k)], surface_maps);
      if (!images) return tl::unexpected(images.error());
      if (auto ok = clip.video.AppendFrame(std::move(images->bgr)); !ok) {
        return tl::unexpected(ok.error());
      }
      if (auto ok = truth.masks.AppendMask(images->mask); !ok) return tl::unexpected(ok.error());
      if (surface_maps) truth.surface.push_back(std::move(images->surface));
      const int done = start + k + 1;
      progress.Report(static_cast<double>(done) / frames,
                      "rendered frame " + std::to_string(done) + " of " + std::to_string(frames));
    }
  }
  return clip;
}

Expected<studio::StudioClip> RenderStudioClip(const studio::StudioScene& scene,
                                              const Progress& progress) {
  auto context = GlContext::CreateOffscreen();
  if (!context) return tl::unexpected(context.error());
  return RenderStudioClip(**context, scene, progress);
}

}  // namespace swan::render

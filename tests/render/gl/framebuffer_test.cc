#include "render/gl/framebuffer.h"

#include <glad/gl.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "render/gl/gl_objects.h"
#include "tests/render/gl/gl_test_env.h"

namespace swan::render {
namespace {

constexpr int kWidth = 6;
constexpr int kHeight = 4;

TEST(Framebuffer, ReadBackPutsGlsBottomRowAtTheBottomOfTheImage) {
  GlContext& context = testing::TestGlContext();
  const GladGLContext& gl = context.Gl();
  auto fb = Framebuffer::Create(context, kWidth, kHeight);
  ASSERT_TRUE(fb) << fb.error().message;
  fb->Clear(0.0F, 0.0F, 1.0F, 1.0F);
  gl.Enable(GL_SCISSOR_TEST);
  gl.Scissor(0, 0, kWidth, 1);  // GL's first row: the bottom of the picture
  const GLfloat red[4] = {1.0F, 0.0F, 0.0F, 1.0F};
  gl.ClearBufferfv(GL_COLOR, 0, red);
  gl.Scissor(0, 0, 1, kHeight);  // GL's first column: the left edge
  const GLfloat green[4] = {0.0F, 1.0F, 0.0F, 0.5F};
  gl.ClearBufferfv(GL_COLOR, 0, green);
  gl.Disable(GL_SCISSOR_TEST);

  auto bgr = fb->ReadColour();
  ASSERT_TRUE(bgr) << bgr.error().message;
  ASSERT_EQ(bgr->type(), CV_8UC3);
  ASSERT_EQ(bgr->cols, kWidth);
  ASSERT_EQ(bgr->rows, kHeight);
  EXPECT_EQ(bgr->at<cv::Vec3b>(kHeight - 1, 3), cv::Vec3b(0, 0, 255));  // bottom: red
  EXPECT_EQ(bgr->at<cv::Vec3b>(0, 3), cv::Vec3b(255, 0, 0));            // top: blue
  EXPECT_EQ(bgr->at<cv::Vec3b>(0, 0), cv::Vec3b(0, 255, 0));            // left: green

  auto bgra = fb->ReadColour(/*with_alpha=*/true);
  ASSERT_TRUE(bgra);
  ASSERT_EQ(bgra->type(), CV_8UC4);
  EXPECT_NEAR(bgra->at<cv::Vec4b>(1, 0)[3], 128, 1);
  EXPECT_EQ(bgra->at<cv::Vec4b>(1, 3)[3], 255);
}

TEST(Framebuffer, ReadBackReusesItsImageOnceTheCallerLetsGoAndNeverOverwritesAHeldOne) {
  GlContext& context = testing::TestGlContext();
  auto fb = Framebuffer::Create(context, 64, 32);
  ASSERT_TRUE(fb) << fb.error().message;
  fb->Clear(1.0F, 0.0F, 0.0F, 1.0F);
  const unsigned char* first_data = nullptr;
  {
    auto first = fb->ReadColour();
    ASSERT_TRUE(first);
    first_data = first->data;
  }
  auto held = fb->ReadColour();
  ASSERT_TRUE(held);
  EXPECT_EQ(held->data, first_data) << "a dropped image is handed out again";
  EXPECT_EQ(held->at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 255));

  fb->Clear(0.0F, 0.0F, 1.0F, 1.0F);
  auto next = fb->ReadColour();
  ASSERT_TRUE(next);
  EXPECT_NE(next->data, held->data) << "an image the caller holds is never written again";
  EXPECT_EQ(held->at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(next->at<cv::Vec3b>(5, 5), cv::Vec3b(255, 0, 0));

  cv::Mat into;
  ASSERT_TRUE(fb->ReadColourInto(into));
  const unsigned char* into_data = into.data;
  fb->Clear(0.0F, 1.0F, 0.0F, 1.0F);
  ASSERT_TRUE(fb->ReadColourInto(into));
  EXPECT_EQ(into.data, into_data) << "ReadColourInto keeps a buffer of the right size";
  EXPECT_EQ(into.at<cv::Vec3b>(31, 63), cv::Vec3b(0, 255, 0));
  ASSERT_TRUE(fb->ReadColourInto(into, /*with_alpha=*/true));
  EXPECT_EQ(into.type(), CV_8UC4);
  EXPECT_EQ(into.at<cv::Vec4b>(0, 0), cv::Vec4b(0, 255, 0, 255));
}

TEST(Framebuffer, ExtraAttachmentsTakeShaderOutputsAndReadBackTopLeft) {
  GlContext& context = testing::TestGlContext();
  const GladGLContext& gl = context.Gl();
  auto fb = Framebuffer::Create(context, kWidth, kHeight,
                                {AttachmentFormat::kR32Ui, AttachmentFormat::kRg32F});
  ASSERT_TRUE(fb) << fb.error().message;
  EXPECT_EQ(fb->ExtraCount(), 2);
  fb->Clear(0.0F, 0.0F, 0.0F, 1.0F);

  // A full-screen triangle writing its pixel row into every attachment.
  constexpr const char* kVertex = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
})";
  constexpr const char* kFragment = R"(#version 330 core
layout(location = 0) out vec4 colour;
layout(location = 1) out uint id;
layout(location = 2) out vec2 surface;
void main() {
  colour = vec4(1.0);
  id = uint(gl_FragCoord.y) + 7u;
  surface = vec2(gl_FragCoord.x, -gl_FragCoord.y);
})";
  auto program = ShaderProgram::Build(gl, "test", kVertex, kFragment);
  ASSERT_TRUE(program) << program.error().message;
  GlObject vao(gl, GlObjectKind::kVertexArray);
  fb->Bind();
  program->Use();
  gl.BindVertexArray(vao.Id());
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  gl.BindVertexArray(0);
  ASSERT_TRUE(CheckGlError(gl, "drawing"));

  auto ids = fb->ReadAttachment(0);
  ASSERT_TRUE(ids) << ids.error().message;
  ASSERT_EQ(ids->type(), CV_32SC1);
  EXPECT_EQ(ids->at<int>(kHeight - 1, 2), 7);  // GL row 0 is the image's last row
  EXPECT_EQ(ids->at<int>(0, 2), 7 + kHeight - 1);

  auto surface = fb->ReadAttachment(1);
  ASSERT_TRUE(surface);
  ASSERT_EQ(surface->type(), CV_32FC2);
  EXPECT_FLOAT_EQ(surface->at<cv::Vec2f>(0, 4)[0], 4.5F);
  EXPECT_FLOAT_EQ(surface->at<cv::Vec2f>(0, 4)[1], -(kHeight - 0.5F));

  auto out_of_range = fb->ReadAttachment(2);
  ASSERT_FALSE(out_of_range);
  EXPECT_EQ(out_of_range.error().code, ErrorCode::kInvalidArgument);
}

TEST(Framebuffer, ZeroOrHugeSizesAreInvalidArguments) {
  GlContext& context = testing::TestGlContext();
  for (auto [w, h] : {std::pair{0, 10}, std::pair{10, 0}, std::pair{-3, 4},
                      std::pair{Framebuffer::kMaxSidePx + 1, 4}}) {
    auto fb = Framebuffer::Create(context, w, h);
    ASSERT_FALSE(fb);
    EXPECT_EQ(fb.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(fb.error().message.find(std::to_string(w) + "x" + std::to_string(h)),
              std::string::npos)
        << fb.error().message;
  }
}

TEST(ShaderProgram, ACompileErrorNamesTheProgramAndTheStage) {
  GlContext& context = testing::TestGlContext();
  auto program = ShaderProgram::Build(context.Gl(), "broken", "#version 330 core\nvoid main() {}",
                                      "#version 330 core\nvoid main() { nonsense; }");
  ASSERT_FALSE(program);
  EXPECT_EQ(program.error().code, ErrorCode::kInternal);
  EXPECT_NE(program.error().message.find("\"broken\""), std::string::npos);
  EXPECT_NE(program.error().message.find("fragment"), std::string::npos);
}

}  // namespace
}  // namespace swan::render

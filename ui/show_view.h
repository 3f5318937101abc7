// The 3D show view: a QOpenGLWidget whose context render::GlContext::WrapHost adopts, drawing with
// the same render::ShowRenderer as `swan render` into the widget's framebuffer, so a grab of the
// widget and `swan render` of the same show, time and camera agree within the snapshot
// tolerance (DESIGN.md §10).
//
// Cameras: the presets of render/camera.h (audience, top, orbit), framed on the displayed show's
// bounds, then moved by the mouse: left drag orbits about the target, right (or middle) drag
// pans, the wheel zooms. Choosing a preset again resets the mouse's changes.
//
// Shows: the planned show (after Preview) and the flyable one (after the safety filter). The
// view displays the flyable show when there is one, unless the user chose the plan.
#pragma once

#include <QOpenGLWidget>
#include <QPoint>
#include <QString>
#include <memory>

#include "core/model/show.h"
#include "render/camera.h"
#include "render/gl/gl_context.h"
#include "render/show/show_renderer.h"
#include "render/show/show_scene.h"

class QLabel;

namespace swan::ui {

enum class DisplayedShow { kPlan, kSafe };

class ShowView : public QOpenGLWidget {
  Q_OBJECT

 public:
  explicit ShowView(QWidget* parent = nullptr);
  ~ShowView() override;

  // Either may be null. The view keeps them alive while it draws them.
  void SetShows(std::shared_ptr<const Show> plan, std::shared_ptr<const Show> safe);
  [[nodiscard]] bool HasShow() const { return Displayed() != nullptr; }
  // The show drawn now (nullptr when none).
  [[nodiscard]] const Show* Displayed() const;
  [[nodiscard]] DisplayedShow DisplayedKind() const;
  // Prefer the plan (true) or the flyable show (false, the default) when both exist.
  void SetPreferPlan(bool prefer_plan);
  [[nodiscard]] bool PrefersPlan() const { return prefer_plan_; }

  void SetTime(double time_s);
  [[nodiscard]] double TimeS() const { return time_s_; }

  void SetCameraPreset(render::CameraPreset preset);
  [[nodiscard]] render::CameraPreset CameraPresetUsed() const { return preset_; }
  // The camera drawn with at the widget's current size: the preset, moved by the mouse.
  [[nodiscard]] render::Camera CurrentCamera() const;
  // The preset camera alone, as `swan render --camera` frames it for this widget's aspect.
  [[nodiscard]] render::Camera PresetCameraNow() const;

  void SetRenderOptions(const render::ShowRenderOptions& options);
  [[nodiscard]] const render::ShowRenderOptions& RenderOptions() const { return options_; }

  // The GL error that keeps the view from drawing (empty when it draws).
  [[nodiscard]] const QString& GlError() const { return gl_error_; }
  // The renderer string of the adopted context ("llvmpipe (LLVM 15.0.6, 256 bits)").
  [[nodiscard]] QString RendererName() const;

  // Draws the show at `time_s` with `camera` off-screen on this widget's context (for the
  // comparison with the widget's own pixels); 8-bit BGR.
  Expected<cv::Mat> RenderOffscreen(double time_s, const render::Camera& camera, int width,
                                    int height);

 Q_SIGNALS:
  // The camera changed by the mouse or a preset.
  void cameraChanged();
  // Emitted at the end of each paintGL, with the seconds the draw took.
  void frameDrawn(double seconds);

 protected:
  void initializeGL() override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

 private:
  void ReleaseGl();
  // Hands the displayed show to the renderer if it has another (the context must be current).
  void SyncRenderer();
  [[nodiscard]] std::shared_ptr<const Show> DisplayedPtr() const;
  void UpdateOverlay();
  void ShowChanged();
  [[nodiscard]] double Aspect() const;

  std::shared_ptr<const Show> plan_;
  std::shared_ptr<const Show> safe_;
  // The show the renderer refers to (it keeps a reference), kept alive until it has another;
  // null while it draws empty_show_.
  std::shared_ptr<const Show> uploaded_;
  bool renderer_has_show_ = false;
  const Show empty_show_;
  // ShowBounds of the displayed show, which the presets frame.
  render::Bounds box_ = render::Bounds::Around(Eigen::Vector3d::Zero());
  bool prefer_plan_ = false;
  double time_s_ = 0.0;
  render::CameraPreset preset_ = render::CameraPreset::kAudience;
  render::ShowRenderOptions options_;

  // Mouse changes on top of the preset.
  double yaw_rad_ = 0.0;
  double pitch_rad_ = 0.0;
  double zoom_ = 1.0;
  Eigen::Vector3d pan_m_ = Eigen::Vector3d::Zero();
  QPoint last_mouse_;
  Qt::MouseButton drag_button_ = Qt::NoButton;

  std::unique_ptr<render::GlContext> gl_;
  std::unique_ptr<render::ShowRenderer> renderer_;
  QString gl_error_;
  QLabel* overlay_ = nullptr;
};

}  // namespace swan::ui

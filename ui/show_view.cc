#include "ui/show_view.h"

#include <QLabel>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QSurfaceFormat>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "ui/qt_adapter.h"

namespace swan::ui {
namespace {

// `swan render`'s default azimuth of the orbit camera (its --orbit-angle), so that the orbit
// preset frames the show as the CLI does.
constexpr double kOrbitPresetDeg = 30.0;
// Mouse: radians per pixel dragged, zoom factor per wheel notch (120 units), limits.
constexpr double kOrbitRadPerPx = 0.008;
constexpr double kZoomPerNotch = 0.88;
constexpr double kMinZoom = 0.05;
constexpr double kMaxZoom = 20.0;
// Pitch stays short of the poles so the up vector never becomes parallel to the view.
constexpr double kMaxPitchRad = 1.45;
constexpr int kGlMajor = 3;
constexpr int kGlMinor = 3;

QSurfaceFormat CoreFormat() {
  QSurfaceFormat format;
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(kGlMajor, kGlMinor);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(8);
  format.setSamples(0);
  return format;
}

}  // namespace

ShowView::ShowView(QWidget* parent) : QOpenGLWidget(parent) {
  setObjectName(QStringLiteral("show_view"));
  setFormat(CoreFormat());
  setMinimumSize(320, 180);
  setFocusPolicy(Qt::StrongFocus);
  overlay_ = new QLabel(this);
  overlay_->setObjectName(QStringLiteral("show_view_hint"));
  overlay_->setAlignment(Qt::AlignCenter);
  overlay_->setWordWrap(true);
  overlay_->setAttribute(Qt::WA_TransparentForMouseEvents);
  overlay_->setStyleSheet(
      QStringLiteral("QLabel { color: #c8d0e0; background: transparent; font-size: 15px; }"));
  auto* layout = new QVBoxLayout(this);
  layout->addWidget(overlay_);
  UpdateOverlay();
}

ShowView::~ShowView() {
  if (context() != nullptr) {
    makeCurrent();
    ReleaseGl();
    doneCurrent();
  }
}

void ShowView::ReleaseGl() {
  renderer_.reset();
  gl_.reset();
  uploaded_.reset();
  renderer_has_show_ = false;
}

std::shared_ptr<const Show> ShowView::DisplayedPtr() const {
  if (prefer_plan_ && plan_) return plan_;
  if (safe_) return safe_;
  return plan_;
}

void ShowView::SyncRenderer() {
  if (!renderer_) return;
  std::shared_ptr<const Show> now = DisplayedPtr();
  if (renderer_has_show_ && now == uploaded_) return;
  renderer_->SetShow(now ? *now : empty_show_);
  uploaded_ = std::move(now);
  renderer_has_show_ = true;
}

void ShowView::initializeGL() {
  QOpenGLContext* qt_context = context();
  connect(qt_context, &QOpenGLContext::aboutToBeDestroyed, this,
          [this] {
            makeCurrent();
            ReleaseGl();
            doneCurrent();
          },
          Qt::DirectConnection);
  auto wrapped = render::GlContext::WrapHost(
      [qt_context](const char* name) -> render::GlProc {
        return reinterpret_cast<render::GlProc>(qt_context->getProcAddress(name));
      },
      [this] {
        makeCurrent();
        return context() != nullptr;
      });
  if (!wrapped) {
    gl_error_ = ErrorText(wrapped.error());
    UpdateOverlay();
    return;
  }
  gl_ = std::move(*wrapped);
  auto renderer = render::ShowRenderer::Create(*gl_);
  if (!renderer) {
    gl_error_ = ErrorText(renderer.error());
    gl_.reset();
    UpdateOverlay();
    return;
  }
  renderer_ = std::move(*renderer);
  gl_error_.clear();
  uploaded_.reset();
  renderer_has_show_ = false;
  SyncRenderer();
  UpdateOverlay();
}

const Show* ShowView::Displayed() const { return DisplayedPtr().get(); }

DisplayedShow ShowView::DisplayedKind() const {
  return Displayed() != nullptr && Displayed() == safe_.get() ? DisplayedShow::kSafe
                                                              : DisplayedShow::kPlan;
}

void ShowView::SetShows(std::shared_ptr<const Show> plan, std::shared_ptr<const Show> safe) {
  const Show* before = Displayed();
  plan_ = std::move(plan);
  safe_ = std::move(safe);
  if (renderer_ && context() != nullptr) {
    makeCurrent();
    SyncRenderer();
    doneCurrent();
  }
  if (before != Displayed()) {
    yaw_rad_ = pitch_rad_ = 0.0;
    zoom_ = 1.0;
    pan_m_.setZero();
  }
  ShowChanged();
}

void ShowView::SetPreferPlan(bool prefer_plan) {
  if (prefer_plan_ == prefer_plan) return;
  prefer_plan_ = prefer_plan;
  if (renderer_ && context() != nullptr) {
    makeCurrent();
    SyncRenderer();
    doneCurrent();
  }
  ShowChanged();
}

void ShowView::ShowChanged() {
  // The renderer has framed the show it was handed already; compute only what it lacks.
  if (renderer_ && renderer_has_show_ && uploaded_ == DisplayedPtr()) {
    box_ = renderer_->ShowBox();
  } else {
    box_ = Displayed() != nullptr ? render::ShowBounds(*Displayed())
                                  : render::Bounds::Around(Eigen::Vector3d::Zero());
  }
  UpdateOverlay();
  Q_EMIT cameraChanged();
  update();
}

void ShowView::SetTime(double time_s) {
  if (time_s == time_s_) return;
  time_s_ = time_s;
  update();
}

void ShowView::SetCameraPreset(render::CameraPreset preset) {
  preset_ = preset;
  yaw_rad_ = pitch_rad_ = 0.0;
  zoom_ = 1.0;
  pan_m_.setZero();
  Q_EMIT cameraChanged();
  update();
}

void ShowView::SetRenderOptions(const render::ShowRenderOptions& options) {
  options_ = options;
  update();
}

QString ShowView::RendererName() const { return gl_ ? ToQString(gl_->RendererString()) : QString(); }

double ShowView::Aspect() const {
  return static_cast<double>(std::max(1, width())) / std::max(1, height());
}

render::Camera ShowView::PresetCameraNow() const {
  return render::PresetCamera(preset_, box_, Aspect(),
                              kOrbitPresetDeg * std::numbers::pi / 180.0);
}

render::Camera ShowView::CurrentCamera() const {
  render::Camera camera = PresetCameraNow();
  if (yaw_rad_ == 0.0 && pitch_rad_ == 0.0 && zoom_ == 1.0 && pan_m_.isZero()) return camera;
  Eigen::Vector3d offset = camera.eye - camera.target;
  Eigen::Vector3d up = camera.up.normalized();
  // Yaw about the world's vertical, then pitch about the camera's right axis.
  const Eigen::AngleAxisd yaw(yaw_rad_, Eigen::Vector3d::UnitZ());
  offset = yaw * offset;
  up = yaw * up;
  const Eigen::Vector3d right = (-offset).cross(up).normalized();
  const Eigen::AngleAxisd pitch(pitch_rad_, right);
  offset = pitch * offset;
  up = pitch * up;
  const double distance = offset.norm();
  offset *= zoom_;
  camera.target += pan_m_;
  camera.eye = camera.target + offset;
  camera.up = up;
  // Keep the whole show inside the clip planes when zooming out.
  camera.far_m = std::max(camera.far_m, camera.far_m * zoom_ + distance);
  camera.near_m = std::min(camera.near_m, 0.5 * offset.norm());
  return camera;
}

void ShowView::paintGL() {
  if (!renderer_) return;
  SyncRenderer();
  const Show* now = Displayed();
  const auto start = std::chrono::steady_clock::now();
  const qreal ratio = devicePixelRatioF();
  const int width_px = std::max(1, static_cast<int>(std::lround(width() * ratio)));
  const int height_px = std::max(1, static_cast<int>(std::lround(height() * ratio)));
  render::ShowRenderOptions options = options_;
  // Without a show there is no volume to outline: only the sky and the ground.
  if (now == nullptr) options.show_volume = false;
  auto drawn = renderer_->Draw(time_s_, CurrentCamera(), width_px, height_px, options);
  if (!drawn) {
    gl_error_ = ErrorText(drawn.error());
    UpdateOverlay();
    return;
  }
  Q_EMIT frameDrawn(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

Expected<cv::Mat> ShowView::RenderOffscreen(double time_s, const render::Camera& camera,
                                            int width, int height) {
  if (!renderer_) {
    return MakeError(ErrorCode::kUnavailable, "the show view has no GL context: " +
                                                  ToStdString(gl_error_));
  }
  makeCurrent();
  auto image = renderer_->Render(time_s, camera, width, height, options_);
  doneCurrent();
  return image;
}

void ShowView::UpdateOverlay() {
  QString text;
  if (!gl_error_.isEmpty()) {
    text = tr("The 3D view cannot draw: %1").arg(gl_error_);
  } else if (!HasShow()) {
    text = tr("No show yet.\nType a prompt and press Preview (Ctrl+Return) to plan the "
              "formation.");
  }
  overlay_->setText(text);
  overlay_->setVisible(!text.isEmpty());
}

void ShowView::mousePressEvent(QMouseEvent* event) {
  last_mouse_ = event->position().toPoint();
  drag_button_ = event->button();
  setFocus(Qt::MouseFocusReason);
  event->accept();
}

void ShowView::mouseMoveEvent(QMouseEvent* event) {
  if (drag_button_ == Qt::NoButton) return;
  const QPoint now = event->position().toPoint();
  const QPoint delta = now - last_mouse_;
  last_mouse_ = now;
  if (drag_button_ == Qt::LeftButton) {
    yaw_rad_ -= delta.x() * kOrbitRadPerPx;
    pitch_rad_ = std::clamp(pitch_rad_ + delta.y() * kOrbitRadPerPx, -kMaxPitchRad, kMaxPitchRad);
  } else {
    // Pan in the view plane by the distance a pixel covers at the target.
    const render::Camera camera = CurrentCamera();
    const Eigen::Vector3d forward = (camera.target - camera.eye).normalized();
    const Eigen::Vector3d right = forward.cross(camera.up).normalized();
    const Eigen::Vector3d up = right.cross(forward);
    const double metres_per_px = 2.0 * (camera.target - camera.eye).norm() *
                                 std::tan(0.5 * camera.vertical_fov_deg * std::numbers::pi / 180.0) /
                                 std::max(1, height());
    pan_m_ += (-delta.x() * right + delta.y() * up) * metres_per_px;
  }
  Q_EMIT cameraChanged();
  update();
  event->accept();
}

void ShowView::mouseReleaseEvent(QMouseEvent* event) {
  drag_button_ = Qt::NoButton;
  event->accept();
}

void ShowView::wheelEvent(QWheelEvent* event) {
  const double notches = event->angleDelta().y() / 120.0;
  zoom_ = std::clamp(zoom_ * std::pow(kZoomPerNotch, notches), kMinZoom, kMaxZoom);
  Q_EMIT cameraChanged();
  update();
  event->accept();
}

void ShowView::resizeEvent(QResizeEvent* event) {
  QOpenGLWidget::resizeEvent(event);
  Q_EMIT cameraChanged();
}

}  // namespace swan::ui

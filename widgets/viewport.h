// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/camera.h"
#include "model/transfer_function.h"
#include "pipeline/frame_pipeline.h"

#include <QMetaType>
#include <QOpenGLWidget>
#include <QPoint>

#include <map>
#include <memory>
#include <optional>
#include <vector>

class QTimer;

namespace slabcast {

class GlCompositor;

/// The 3D view: draws one level of a hierarchy with the slab pipeline and the GL compositor, and lets the
/// user navigate: left drag rotates (trackball), middle or shift+left drag pans, the wheel zooms (dolly
/// for perspective, parallel scale for orthographic); keys R (reset), X/Y/Z (view along +axis, with shift
/// along -axis), I (isometric), O (orthographic/perspective).
///
/// Level of detail: with Auto on, a frame during navigation draws the finest level whose last frame time
/// (chooseAutoLevel) fits the budget; once the user stops, a zero timer refines one level per event-loop
/// turn down to the finest. Frames run on the GUI thread (the pipeline meshes on its workers meanwhile,
/// but render() blocks until the frame is composited): a finest level that takes a second to mesh
/// blocks the interface for that second. Transfer-function and orthographic zoom/pan changes re-use the
/// meshes.
class Viewport : public QOpenGLWidget {
    Q_OBJECT
  public:
    explicit Viewport(QWidget* parent = nullptr);
    ~Viewport() override;

    /// The levels to draw, finest first (all with the same fields). `newData` resets the camera and the
    /// field; otherwise (more levels of the same data arrived) the camera stays.
    void setLevels(std::vector<std::shared_ptr<const Volume>> levels, bool newData);
    const std::vector<std::shared_ptr<const Volume>>& levels() const { return m_levels; }
    /// Throws RangeError for a field index outside the volume's fields.
    void setField(int field);
    void setTransferFunction(const TransferFunction& tf);
    void setClipBox(const std::optional<Bounds>& box);
    /// Auto level of detail (with its budget in seconds), or always `fixedLevel` (clamped to the levels).
    void setLevelChoice(bool autoLevel, int fixedLevel, double budgetSeconds);
    /// Linear rgb the frame is drawn over.
    void setBackground(const glm::dvec3& linearRgb);

    const Camera& camera() const { return m_camera; }
    void setCamera(const Camera& camera);
    void resetCamera();
    void viewAlong(ViewAxis axis);
    void viewIsometric();
    void toggleProjection();
    /// Rotates as a left drag of (dx, dy) pixels does; pans and zooms as the mouse does (factor < 1 zooms in).
    void rotateBy(double dxPixels, double dyPixels);
    void panBy(double dxPixels, double dyPixels);
    void zoomBy(double factor);

    /// The level the last frame drew (0 = finest), -1 before the first.
    int lastLevel() const { return m_lastLevel; }
    /// Last frame times in seconds per level, NaN when not measured (frames that re-used meshes are not
    /// counted: they say nothing about navigation).
    std::vector<double> levelTimes() const;
    /// The GL compositor's renderer, empty before initializeGL.
    QString renderer() const;

  Q_SIGNALS:
    /// A frame was drawn: the level, its pipeline stats, and the wall time of the whole frame (seconds).
    void frameRendered(int level, const slabcast::FrameStats& stats, double seconds);
    void renderFailed(const QString& message);

  protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;

  private:
    struct GlState;
    void releaseGl();
    void contextDestroyed();
    void beginInteraction();
    void endInteraction();
    int levelToDraw();
    void drawBackgroundOnly();
    Bounds dataBounds() const;

    std::vector<std::shared_ptr<const Volume>> m_levels;
    std::map<const Volume*, double> m_times; ///< last re-meshing frame time per level
    FramePipeline m_pipeline;
    PipelineSettings m_settings;
    std::unique_ptr<GlCompositor> m_compositor;
    std::unique_ptr<GlState> m_gl;
    std::shared_ptr<const TransferTable> m_table;
    Camera m_camera;
    std::size_t m_field = 0;
    glm::dvec3 m_background{0.1, 0.1, 0.12};
    bool m_auto = true;
    int m_fixedLevel = 0;
    double m_budget = 0.033;
    bool m_interacting = false;
    int m_drawLevel = 0;
    int m_lastLevel = -1;
    bool m_refineQueued = false;
    QPoint m_lastMouse;
    Qt::MouseButton m_dragButton = Qt::NoButton;
    bool m_panning = false;
    QTimer* m_wheelIdle;
};

} // namespace slabcast

Q_DECLARE_METATYPE(slabcast::FrameStats)

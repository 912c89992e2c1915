// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/camera.h"
#include "model/transfer_function.h"

#include <QUndoCommand>

#include <functional>
#include <optional>

namespace slabcast {

/// Undo commands of the workbench. Each holds the state before and after one user edit and a setter that
/// puts a state back into the GUI (a dock or the viewport). They are pushed after the edit happened: the
/// first redo() (QUndoStack::push calls it) does nothing. Consecutive commands with the same non-zero
/// `mergeKey` (edits of one spin box, one drag) merge into one step.
enum class UndoKind { TransferFunction = 1, ClipBox = 2, Camera = 3 };

/// A transfer-function edit: `apply` is called with the function to show (the dock's applyTransferFunction).
class TransferFunctionCommand : public QUndoCommand {
  public:
    TransferFunctionCommand(TransferFunction before, TransferFunction after, int mergeKey,
                            std::function<void(const TransferFunction&)> apply);
    void undo() override;
    void redo() override;
    int id() const override { return int(UndoKind::TransferFunction); }
    /// Merges `other` (a later edit) when both have the same non-zero merge key.
    bool mergeWith(const QUndoCommand* other) override;
    const TransferFunction& after() const { return m_after; }

  private:
    TransferFunction m_before, m_after;
    int m_key;
    std::function<void(const TransferFunction&)> m_apply;
    bool m_done = true;
};

/// A clip-box change (enable, disable, bound edited, reset): nullopt is "clipping off".
class ClipBoxCommand : public QUndoCommand {
  public:
    ClipBoxCommand(std::optional<Bounds> before, std::optional<Bounds> after, int mergeKey,
                   std::function<void(const std::optional<Bounds>&)> apply);
    void undo() override;
    void redo() override;
    int id() const override { return int(UndoKind::ClipBox); }
    bool mergeWith(const QUndoCommand* other) override;

  private:
    std::optional<Bounds> m_before, m_after;
    int m_key;
    std::function<void(const std::optional<Bounds>&)> m_apply;
    bool m_done = true;
};

/// A camera move: one drag (press to release), one key, one wheel burst, one menu action.
class CameraCommand : public QUndoCommand {
  public:
    CameraCommand(Camera before, Camera after, std::function<void(const Camera&)> apply);
    void undo() override;
    void redo() override;
    int id() const override { return int(UndoKind::Camera); }

  private:
    Camera m_before, m_after;
    std::function<void(const Camera&)> m_apply;
    bool m_done = true;
};

/// Exact equality of every member (for "did the camera move at all").
bool sameCamera(const Camera& a, const Camera& b);
/// Exact equality of points, range, scale, unit distance and name.
bool sameTransferFunction(const TransferFunction& a, const TransferFunction& b);
bool sameClipBox(const std::optional<Bounds>& a, const std::optional<Bounds>& b);

} // namespace slabcast

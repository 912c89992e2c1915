// SPDX-License-Identifier: BSD-3-Clause
#include "undo_commands.h"

#include <QCoreApplication>

namespace slabcast {

TransferFunctionCommand::TransferFunctionCommand(TransferFunction before, TransferFunction after, int mergeKey,
                                                 std::function<void(const TransferFunction&)> apply)
    : m_before(std::move(before)), m_after(std::move(after)), m_key(mergeKey), m_apply(std::move(apply)) {
    setText(QCoreApplication::translate("slabcast::UndoCommands", "Transfer function edit"));
}

void TransferFunctionCommand::undo() { m_apply(m_before); }

void TransferFunctionCommand::redo() {
    if (m_done) { // pushed after the edit: already shown
        m_done = false;
        return;
    }
    m_apply(m_after);
}

bool TransferFunctionCommand::mergeWith(const QUndoCommand* other) {
    const auto* o = dynamic_cast<const TransferFunctionCommand*>(other);
    if (!o || m_key == 0 || o->m_key != m_key) return false;
    m_after = o->m_after;
    return true;
}

ClipBoxCommand::ClipBoxCommand(std::optional<Bounds> before, std::optional<Bounds> after, int mergeKey,
                               std::function<void(const std::optional<Bounds>&)> apply)
    : m_before(before), m_after(after), m_key(mergeKey), m_apply(std::move(apply)) {
    setText(QCoreApplication::translate("slabcast::UndoCommands", "Clip box change"));
}

void ClipBoxCommand::undo() { m_apply(m_before); }

void ClipBoxCommand::redo() {
    if (m_done) {
        m_done = false;
        return;
    }
    m_apply(m_after);
}

bool ClipBoxCommand::mergeWith(const QUndoCommand* other) {
    const auto* o = dynamic_cast<const ClipBoxCommand*>(other);
    if (!o || m_key == 0 || o->m_key != m_key) return false;
    m_after = o->m_after;
    return true;
}

CameraCommand::CameraCommand(Camera before, Camera after, std::function<void(const Camera&)> apply)
    : m_before(before), m_after(after), m_apply(std::move(apply)) {
    setText(QCoreApplication::translate("slabcast::UndoCommands", "Camera move"));
}

void CameraCommand::undo() { m_apply(m_before); }

void CameraCommand::redo() {
    if (m_done) {
        m_done = false;
        return;
    }
    m_apply(m_after);
}

bool sameCamera(const Camera& a, const Camera& b) {
    return a.eye == b.eye && a.centre == b.centre && a.up == b.up && a.viewAngle == b.viewAngle &&
           a.projection == b.projection && a.parallelScale == b.parallelScale;
}

bool sameTransferFunction(const TransferFunction& a, const TransferFunction& b) {
    if (a.colors.size() != b.colors.size() || a.opacities.size() != b.opacities.size()) return false;
    for (std::size_t i = 0; i < a.colors.size(); ++i)
        if (a.colors[i].t != b.colors[i].t || a.colors[i].rgb != b.colors[i].rgb) return false;
    for (std::size_t i = 0; i < a.opacities.size(); ++i)
        if (a.opacities[i].t != b.opacities[i].t || a.opacities[i].opacity != b.opacities[i].opacity) return false;
    return a.rangeMin == b.rangeMin && a.rangeMax == b.rangeMax && a.scale == b.scale &&
           a.unitDistance == b.unitDistance && a.name == b.name;
}

bool sameClipBox(const std::optional<Bounds>& a, const std::optional<Bounds>& b) {
    if (a.has_value() != b.has_value()) return false;
    return !a || (a->min == b->min && a->max == b->max);
}

} // namespace slabcast

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <QLocale>
#include <QString>

#include <cstddef>

namespace slabcast {

// Numbers as the workbench shows them: in the user's locale (German: 12.323 Punkte, 17,1 ms, 555,8 KiB),
// while files keep the C locale.

/// "17.1 ms" from seconds, one decimal.
inline QString millisecondsText(double seconds, const QLocale& locale = QLocale()) {
    return locale.toString(seconds * 1000.0, 'f', 1) + QStringLiteral(" ms");
}

/// "555.8 KiB", "1.0 MiB": binary units, one decimal.
inline QString bytesText(std::size_t bytes, const QLocale& locale = QLocale()) {
    return locale.formattedDataSize(qint64(bytes), 1, QLocale::DataSizeIecFormat);
}

} // namespace slabcast

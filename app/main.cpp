// SPDX-License-Identifier: BSD-3-Clause
// slabcast: the exploration workbench. `slabcast [FILE|SESSION.slabcast]` or
// `slabcast --demo halos|marschner-lobb|boundary-layer [--points N]`; `--lang de` overrides the system locale.
#include "data/memory_budget.h"
#include "main_window.h"
#include "demo/demo_scenes.h"
#include "viewport.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QIcon>
#include <QLibraryInfo>
#include <QLocale>
#include <QPainter>
#include <QTimer>
#include <QTranslator>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    slabcast::tuneAllocatorForLongSessions(); // before any thread starts
    try {
        QApplication app(argc, argv);
        QApplication::setApplicationName("Slabcast");
        QApplication::setOrganizationName("Slabcast");
        QApplication::setApplicationVersion("0.1.0");
        QApplication::setWindowIcon(QIcon(":/icons/slabcast.svg"));

        QCommandLineParser parser;
        parser.setApplicationDescription("Interactive previewer for volume data on arbitrary meshes");
        parser.addHelpOption();
        parser.addVersionOption();
        QCommandLineOption demo("demo", "Open a built-in demo scene: halos, marschner-lobb or boundary-layer.", "scene", "halos");
        QCommandLineOption points("points", "Points of the demo scene.", "count", "200000");
        QCommandLineOption screenshot("screenshot", "Save the window as an image once the data is shown, then quit.",
                                      "image");
        QCommandLineOption lang("lang", "User interface language (e.g. de, en), instead of the system locale.", "code");
        parser.addOption(lang);
        parser.addOption(demo);
        parser.addOption(points);
        parser.addOption(screenshot);
        parser.addPositionalArgument("file", "Data file to open (default: the halos demo scene).");
        parser.process(app);

        // The language: --lang, else the system locale. English is built in; a missing translation is no error.
        const QLocale locale = parser.isSet(lang) ? QLocale(parser.value(lang)) : QLocale();
        QTranslator translator, qtTranslator;
        if (translator.load(locale, "slabcast", "_", ":/i18n")) QApplication::installTranslator(&translator);
        else if (parser.isSet(lang) && !parser.value(lang).startsWith("en"))
            std::fprintf(stderr, "slabcast: no translation for %s, using English\n", qPrintable(parser.value(lang)));
        if (qtTranslator.load(locale, "qtbase", "_", QLibraryInfo::path(QLibraryInfo::TranslationsPath)))
            QApplication::installTranslator(&qtTranslator);
        if (parser.isSet(lang)) QLocale::setDefault(locale);

        // Bad options: a clear message and exit 2, before any window opens.
        const auto usageError = [](const QString& message) {
            std::fprintf(stderr, "slabcast: %s\n", qPrintable(message));
            return 2;
        };
        if (parser.isSet(demo) && !slabcast::demoSceneFromName(parser.value(demo).toStdString()))
            return usageError(QString("unknown demo scene '%1': expected %2")
                                  .arg(parser.value(demo), QString::fromUtf8(slabcast::kDemoSceneNames.data(),
                                                                             qsizetype(slabcast::kDemoSceneNames.size()))));
        bool pointsOk = false;
        const qulonglong demoPoints = parser.value(points).toULongLong(&pointsOk);
        if (!pointsOk || demoPoints < 4 || demoPoints > 100000000)
            return usageError(QString("--points expects a whole number of points in [4, 100000000], got '%1'")
                                  .arg(parser.value(points)));
        if (parser.positionalArguments().size() > 1)
            return usageError(QString("one data file or session at most, got %1").arg(parser.positionalArguments().size()));

        slabcast::MainWindow window;
        if (parser.isSet(screenshot)) {
            // Scripted use (tests, documentation): grab the window once the data is shown, then quit with
            // 0, or with 2 and the message when loading failed.
            window.setInteractive(false);
            const QString image = parser.value(screenshot);
            QObject::connect(&window, &slabcast::MainWindow::loadFinished, &app,
                             [&window, image](bool ok, const QString& error) {
                                 if (!ok) {
                                     std::fprintf(stderr, "slabcast: %s\n", qPrintable(error));
                                     // Queued: a load may fail before the event loop runs, and an exit()
                                     // before exec() would be forgotten.
                                     QMetaObject::invokeMethod(qApp, [] { QApplication::exit(2); },
                                                               Qt::QueuedConnection);
                                     return;
                                 }
                                 // Meshing runs in the background: grab once the viewport has drawn every
                                 // level it had (idle), or after 5 minutes whatever it shows.
                                 auto grab = [&window, image] {
                                     static bool done = false;
                                     if (done) return;
                                     done = true;
                                     // The window, with the viewport's own picture over it: grab() leaves
                                     // out what its QPainter draws over the GL frame (the colour legend).
                                     QPixmap shot = window.grab();
                                     {
                                         QPainter painter(&shot);
                                         slabcast::Viewport* vp = window.viewport();
                                         const QImage frame = vp->grabFramebuffer();
                                         painter.drawImage(QRect(vp->mapTo(&window, QPoint(0, 0)), vp->size()), frame);
                                     }
                                     const bool saved = shot.save(image);
                                     if (!saved) std::fprintf(stderr, "slabcast: cannot write %s\n", qPrintable(image));
                                     QApplication::exit(saved ? 0 : 2);
                                 };
                                 QObject::connect(window.viewport(), &slabcast::Viewport::idle, &window,
                                                  [grab] { QTimer::singleShot(100, grab); });
                                 if (!window.viewport()->framePending()) QTimer::singleShot(500, &window, [&window, grab] {
                                     if (!window.viewport()->framePending()) grab();
                                 });
                                 QTimer::singleShot(300000, &window, grab);
                             });
        } else {
            window.restoreLayout();
        }
        window.show();
        const QStringList files = parser.positionalArguments();
        if (!files.isEmpty() && !parser.isSet(demo)) {
            if (files.first().endsWith(".slabcast", Qt::CaseInsensitive)) {
                const QString error = window.openSession(files.first());
                if (!error.isEmpty() && parser.isSet(screenshot)) {
                    std::fprintf(stderr, "slabcast: %s\n", qPrintable(error));
                    return 2;
                }
            } else {
                window.openFile(files.first());
            }
        } else {
            window.openDemo(parser.value(demo), demoPoints);
        }
        return QApplication::exec();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "slabcast: fatal: %s\n", e.what());
        return 1;
    } catch (...) {
        std::fprintf(stderr, "slabcast: fatal: unknown exception\n");
        return 1;
    }
}

// SPDX-License-Identifier: BSD-3-Clause
// slabcast: the exploration workbench. `slabcast [FILE]` or `slabcast --demo halos|marschner-lobb [--points N]`.
#include "main_window.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QIcon>
#include <QLocale>
#include <QTimer>
#include <QTranslator>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    try {
        QApplication app(argc, argv);
        QApplication::setApplicationName("Slabcast");
        QApplication::setOrganizationName("Slabcast");
        QApplication::setApplicationVersion("0.1.0");
        QApplication::setWindowIcon(QIcon(":/icons/slabcast.svg"));

        QTranslator translator;
        if (translator.load(QLocale(), "slabcast", "_", ":/i18n")) QApplication::installTranslator(&translator);

        QCommandLineParser parser;
        parser.setApplicationDescription("Interactive previewer for volume data on arbitrary meshes");
        parser.addHelpOption();
        parser.addVersionOption();
        QCommandLineOption demo("demo", "Open a built-in demo scene: halos or marschner-lobb.", "scene", "halos");
        QCommandLineOption points("points", "Points of the demo scene.", "count", "200000");
        QCommandLineOption screenshot("screenshot", "Save the window as an image once the data is shown, then quit.",
                                      "image");
        parser.addOption(demo);
        parser.addOption(points);
        parser.addOption(screenshot);
        parser.addPositionalArgument("file", "Data file to open (default: the halos demo scene).");
        parser.process(app);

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
                                     QApplication::exit(2);
                                     return;
                                 }
                                 QTimer::singleShot(200, &window, [&window, image] {
                                     const bool saved = window.grab().save(image);
                                     if (!saved) std::fprintf(stderr, "slabcast: cannot write %s\n", qPrintable(image));
                                     QApplication::exit(saved ? 0 : 2);
                                 });
                             });
        } else {
            window.restoreLayout();
        }
        window.show();
        const QStringList files = parser.positionalArguments();
        if (!files.isEmpty() && !parser.isSet(demo)) {
            window.openFile(files.first());
        } else {
            bool ok = false;
            const qulonglong n = parser.value(points).toULongLong(&ok);
            window.openDemo(parser.value(demo), ok ? n : 200000);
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
